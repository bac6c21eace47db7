// app/fe_cli.hpp — `flexframe fe FOLDER`: an FE body's data as flexframe reads them
// (docs/fe-import.md).
#pragma once

#include <string>

namespace flexframe::cli {

struct FeArgs {
  std::string folder;
  std::string modes;          ///< "" (every dof), n, or auto
  std::string f_max;          ///< [Hz]
  std::string mode_tol;       ///< for modes = auto
  int frequencies = 6;        ///< how many of the clamped body's lowest frequencies to print
  std::string load;           ///< "fx,fy,fz,tx,ty,tz" at frame_b [N, N·m], in frame_a's axes
  std::string export_folder;  ///< --export-beam: write a DynBeam's FE files there instead
  std::string beam_nelm = "5";
};

/// Reads the folder, builds the body (clamped at frame_a, frame_b rigid), prints what it is made
/// of, its lowest frequencies with frame_b free and, with --load, frame_b's static displacement
/// (u_b [m], theta_b [rad]). With modes, f_max or auto, the same for the modal body.
/// With --export-beam DIR it writes the FE files of the thesis beam (nelm elements) instead.
/// @throws ParameterError naming the file or option.
int fe_info(const FeArgs& a);

}  // namespace flexframe::cli
