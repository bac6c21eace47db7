// app/progress.hpp — what `flexframe run` tells the user while a run goes on, on stderr: a
// progress line on a terminal, and the warning that an undamped beam will make BDF slow.
#pragma once

#include <chrono>
#include <string>

#include "flexframe/core/model.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "models/registry.hpp"

namespace flexframe::cli {

/// One line on stderr, rewritten in place: simulated time, fraction done, steps, wall time and
/// the estimated time left. Shown only when stderr is a terminal and `enabled`, and only once a
/// run has taken a second (shorter runs print nothing); updated at most four times a second;
/// cleared by finish() or the destructor, so that what follows starts on a clean line.
class ProgressLine {
 public:
  ProgressLine(double t_start, double t_end, bool enabled);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  /// SolverOptions::progress: t reached, steps taken.
  void update(double t, long steps);
  /// Clears the line.
  void finish();

 private:
  double t_start_, t_end_;
  bool enabled_, shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// The beams of `model` that have no damping at all and a dynamics of their own (not massless),
/// as one warning naming them, why an undamped beam makes IDA (and RK4) slow and the remedies
/// this model's parameters offer; empty when there are none or `method` is genalpha (its
/// rho_inf < 1 damps the highest modes).
std::string undamped_warning(const Model& model, const ModelSpec& spec, Method method);

}  // namespace flexframe::cli
