// models/thesis_report.hpp — the main job: run the thesis's seven tests and compare with its
// tables 4–6 (models/thesis_reference.hpp) and with the closed-form statics.
#pragma once

#include <string>
#include <vector>

namespace flexframe {

struct ThesisRow {
  std::string table, quantity;  ///< e.g. "4 first amplitude", "translation y"
  double dymola = 0.0, abaqus = 0.0, flexframe = 0.0;
  double closed_form = 0.0;  ///< linear static solution, for steady states (0: none)
};

struct ThesisReport {
  std::vector<ThesisRow> rows;
  std::vector<std::string> notes;  ///< how each number was measured, and why it differs
  double wall_seconds = 0.0;
  std::string to_text() const;
};

/// Runs ForceXZTorqueXZ, ForceYGTorqueY, TranslationX/Y/Z, ReactionForces, ReactionTorques with
/// their default parameters, writes one CSV per model into `out_dir` (created if missing; empty:
/// no files), and measures what the thesis reports.
/// @throws SolverError or ModelError from the runs; std::runtime_error if out_dir is unusable.
ThesisReport run_thesis(const std::string& out_dir);

}  // namespace flexframe
