// flexframe/solver/fixed_step.hpp — the fixed-step integrators (internal to solver/): generalized-α
// (solver/genalpha.cpp) and RK4 (solver/explicit_rk.cpp), and the driver they share
// (solver/fixed_step.cpp: steps, input jumps, consistent outputs, stop requests).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flexframe/core/dae.hpp"
#include "flexframe/solver/ida_solver.hpp"

namespace flexframe::detail {

/// One fixed-step method: holds the differential y (and whatever history it needs) between steps.
class FixedStepMethod {
 public:
  virtual ~FixedStepMethod() = default;
  /// Starts (again) from consistent y, y' at t: at t_start, and after an input's jump.
  virtual void restart(double t, const std::vector<double>& y, const std::vector<double>& yp) = 0;
  /// Advances from t by h; adds its evaluations to stats (steps are counted by the driver).
  /// @throws SolverError with the time, the step and what to change.
  virtual void step(double t, double h, SolverStats& stats) = 0;
  /// The differential y after the last step, and a guess of the rest of y and of y' (the driver
  /// makes them consistent by a projection onto F = 0).
  virtual void state(std::vector<double>& y, std::vector<double>& yp) const = 0;
  /// What to change when the run fails with a step h.
  virtual std::string advice(double h) const = 0;
};

/// Runs `method` from consistent initial values to o.t_end; the same output contract as IDA's
/// simulate(). Each output interval, cut at the inputs' jumps, is split into the fewest equal
/// steps of at most o.dt.
SolverStats simulate_fixed_step(const Dae& dae, const SolverOptions& o, const OutputFn& output,
                                FixedStepMethod& method);

std::unique_ptr<FixedStepMethod> make_genalpha(const Dae& dae, const SolverOptions& o);
std::unique_ptr<FixedStepMethod> make_rk4(const Dae& dae, const SolverOptions& o);

}  // namespace flexframe::detail
