// app/fe_cli.hpp — `flexframe fe FOLDER`: an FE body's data as flexframe reads them
// (docs/fe-import.md).
#pragma once

#include <string>

namespace flexframe::cli {

/// The options as given ("" when not given): each is checked in fe_info, against its rule, before
/// any conversion to a narrower type and before any file is read.
struct FeArgs {
  std::string folder;
  std::string modes;          ///< "" (every dof), n (1 .. the body's coordinates − 6), or auto
  std::string f_max;          ///< [Hz], positive and finite; not with modes
  std::string mode_tol;       ///< (0, 1), only with modes = auto
  std::string frequencies;    ///< "" (6): how many of the lowest frequencies to print, 1 .. 100
  std::string load;           ///< "fx,fy,fz,tx,ty,tz" at frame_b [N, N·m], in frame_a's axes
  std::string export_folder;  ///< --export-beam: write a DynBeam's FE files there instead
  std::string beam_nelm;      ///< "" (5): elements of the exported beam, 1 .. 10000
};

/// Reads the folder, builds the body (clamped at frame_a, frame_b rigid), prints what it is made
/// of, its lowest frequencies with frame_b free and, with --load, frame_b's static displacement
/// (u_b [m], theta_b [rad]). With modes, f_max or auto, the same for the modal body.
/// With --export-beam DIR it writes the FE files of the thesis beam (nelm elements) instead.
/// An option that would not be used (--mode-tol without --modes auto, --nelm without
/// --export-beam, a FOLDER's options with --export-beam) is refused, not ignored.
/// @throws ParameterError naming the file or option; WriteError for --export-beam.
int fe_info(const FeArgs& a);

}  // namespace flexframe::cli
