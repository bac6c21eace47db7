// app/bench.hpp — `flexframe bench`: measurements of the solvers on named models.
//
// - overhead: a clamped-beam model against the bare linear ODE of its own beam (CPU times).
// - wp: a work-precision study of IDA, generalized-α and RK4 against the exact modal reference
//   (models/modal_reference.hpp): DIR/wp.csv, DIR/wp.svg (error against wall time, log-log).
// - scaling: CPU time per simulated second against the problem size, for one beam of nelm
//   elements and for a chain of k beams: DIR/scaling.csv, DIR/scaling.svg, fitted slopes.
//
// Timings are medians over repetitions in this process (a shared machine is noisy); a run whose
// first repetition takes more than 5 s is not repeated. A run over its budget (--budget, wall
// time) is stopped by SIGALRM through SolverOptions::stop_request and recorded as skipped; a run
// whose predicted time (from the runs before it) is over the budget is not started. Failed and
// skipped runs stay in the tables and are marked in the charts.
#pragma once

#include <string>

#include "app/cli_common.hpp"

namespace flexframe::cli {

/// The options of `bench overhead`, as given.
struct OverheadArgs {
  RunArgs run;
  int repeat = 3;
};

/// The model against the bare linear ODE of its own beam (models/bare_ode.hpp): the same solver
/// options and output grid, run in turn `repeat` times in this process; prints the CPU times,
/// their ratio and how far the two q histories are apart.
/// @throws ParameterError, ModelError (not a clamped-beam scene), SolverError.
int bench_overhead(const OverheadArgs& a);

/// The options of `bench wp` and `bench scaling`, as given (empty when not given).
struct StudyArgs {
  RunArgs run;          ///< model, --set, --t-end, --dt-out (wp)
  std::string out_dir;  ///< --out DIR, created if needed
  std::string budget;   ///< --budget S, wall seconds per run (60)
  int repeat = 3;
  bool quick = false;  ///< few points and a short t_end (for the tests)
  /// wp: --modes LIST, comma-separated entries 0 (the full beam), n, auto or auto:TOL; each is a
  /// build of the model with that choice of modes, all against the full beam's reference
  std::string modes;
};

/// Work-precision study on a scene the modal reference solves exactly (ForceXZTorqueXZ-type):
/// IDA over rtol, generalized-α and RK4 over dt; the error of a run is the largest tip
/// displacement error over the output history, relative to the reference's peak tip
/// displacement. The reference is always the full FE beam's (the model without its modal
/// choice), so a modal beam's error includes its truncation; with --modes every entry is run
/// and charted against it. Writes DIR/wp.csv and DIR/wp.svg and prints the table.
/// @throws ParameterError, ModelError (no reference for the scene), WriteError.
int bench_wp(const StudyArgs& a);

/// Cost against size: ForceXZTorqueXZ (material damping, rtol 1e-6, dt_out 1e-2) over nelm, and
/// BeamChain over the number of beams k. Writes DIR/scaling.csv and DIR/scaling.svg and prints
/// the table and the least-squares slope of log cost against log n for each family.
int bench_scaling(const StudyArgs& a);

}  // namespace flexframe::cli
