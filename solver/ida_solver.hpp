// solver/ida_solver.hpp — integrates a Dae with SUNDIALS IDA (variable-order BDF) and the KLU
// sparse direct solver on the exact AD Jacobian; and the static-equilibrium solve.
//
// This folder is the only code that includes SUNDIALS.
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "core/dae.hpp"

namespace flexframe {

struct SolverOptions {
  double t_start = 0.0;   ///< [s]
  double t_end = 1.0;     ///< [s], > t_start
  double dt_out = 1e-2;   ///< output interval [s], > 0; output is interpolated, never limits steps
  double rtol = 1e-6;     ///< relative tolerance, > 0
  double atol = 1e-8;     ///< absolute tolerance, > 0
  double max_step = 0.0;  ///< largest step [s]; 0 = no limit
  long max_steps = 1000000;  ///< steps allowed in the whole run
  /// Output rows allowed: (t_end − t_start)/dt_out + 1 beyond this is refused before the run
  /// (10^7 rows of a beam model are gigabytes of CSV).
  long max_outputs = 10000000;
  /// When set, the run stops with Interrupted as soon as *stop_request is nonzero (checked at
  /// every residual evaluation; a signal handler may set it).
  const volatile std::sig_atomic_t* stop_request = nullptr;
  /// Include the algebraic unknowns in IDA's local error test. Off by default: they follow from
  /// the states (index 1), and the outputs are projected onto F = 0 at each output time instead.
  bool algebraic_error_test = false;
};

struct SolverStats {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, linear_setups = 0;
  long nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
  int outputs = 0;
  double last_step = 0.0;
  std::string to_text() const;
};

/// @throws ParameterError naming the first option that is out of range, its value and the rule.
void check_solver_options(const SolverOptions& options);

/// Called at t_start and at every output time with y(t) and y'(t) (size dae.size()).
using OutputFn = std::function<void(double t, const double* y, const double* yp)>;

/// Consistent initial values (IDACalcIC: algebraic y and differential y' from the differential y
/// of dae.start()), then integration to t_end with output every dt_out.
/// @throws ParameterError for invalid options (each names the option, the value and the rule);
///   SolverError when IDA fails: the message gives the time, IDA's return code, the variables
///   with the largest weighted local error and what to change; Interrupted when stop_request is
///   set. Outputs up to the failure have already been delivered.
SolverStats simulate(const Dae& dae, const SolverOptions& options, const OutputFn& output);

struct StaticOptions {
  double time = 0.0;          ///< time at which loads and prescribed motions are evaluated [s]
  double tol = 1e-10;         ///< on max|F(t, y, 0)|, relative to its initial size or 1
  double pseudo_step = 1e-2;  ///< first pseudo-time step Δτ [s], > 0
  int max_iterations = 500;   ///< pseudo-time steps
};

struct StaticResult {
  std::vector<double> y;
  int pseudo_steps = 0;        ///< continuation steps taken
  int newton_iterations = 0;   ///< Newton iterations over all steps
  double residual_norm = 0.0;  ///< max |F(t, y, 0)| at y
};

/// Static equilibrium, "where does it settle": y' = 0 (nothing moves) and F(t, y, 0) = 0, from
/// y_guess (dae.start() when empty). Newton with KLU inside pseudo-transient continuation: each
/// step is a backward-Euler step of the model's own dynamics, F(t, y, (y − y_prev)/Δτ) = 0, which
/// damps motion, and Δτ grows as the static residual falls (switched evolution relaxation) until
/// the last steps are plain Newton on F(t, y, 0). So the solve lands on the stable equilibrium the
/// motion would reach, not on whichever root is nearest (a pendulum at 170° hangs down).
/// @throws SolverError when the Jacobian is singular (e.g. a free body has no equilibrium) or
///   Newton does not converge, naming the equations with the largest residual.
StaticResult solve_static(const Dae& dae, const StaticOptions& options = {},
                          std::vector<double> y_guess = {});

}  // namespace flexframe
