// app/sweep.hpp — `flexframe sweep`: one model (or scene) run over a grid of parameter values,
// in parallel threads, and under `mpirun -n N` across processes (OpenMPI), ranks taking the runs
// in turn; one result file per run and a summary table.
#pragma once

#include <csignal>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_common.hpp"

namespace flexframe::cli {

/// The options of `sweep`, as given.
struct SweepArgs {
  /// run.model, run.sets (the grid: NAME=VALUE, NAME=A:B:N, NAME=V1,V2,…) and the solver flags
  RunArgs run;
  std::string out_dir, jobs, format;
  std::vector<std::string> summary;  ///< variables whose final and largest |value| are tabled
};

/// One value of a swept parameter: the number and how the user wrote it.
struct SweepValue {
  double value;
  std::string text;
};

/// The values of one `--set`: "E=7e10" (one), "E=6e10:8e10:5" (5 evenly spaced, both ends
/// included), "nelm=2,4,8" or "modes=0,auto" (a list; the parameter's words allowed).
/// @throws ParameterError naming the option, the rule and the text.
std::pair<std::string, std::vector<SweepValue>> parse_sweep_set(const ModelSpec& spec,
                                                                const std::string& set);

/// Every combination of the sets' values, the first set varying slowest.
std::vector<std::vector<std::pair<std::string, SweepValue>>> sweep_grid(
    const ModelSpec& spec, const std::vector<std::string>& sets);

/// Runs the sweep; returns the exit code (0 when every run succeeded).
int sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop_request);

}  // namespace flexframe::cli
