// flexframe/solver/ida_solver.hpp — integrates a Dae with SUNDIALS IDA (variable-order BDF) and the
// KLU sparse direct solver on the exact AD Jacobian, or with a fixed-step method on the same
// residual and Jacobian (generalized-α, solver/genalpha.cpp; RK4, solver/explicit_rk.cpp); and the
// static-equilibrium solve.
//
// This folder is the only code that includes SUNDIALS.
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "flexframe/core/dae.hpp"

namespace flexframe {

/// The integrator of simulate().
enum class Method {
  ida,       ///< SUNDIALS IDA: variable-order, variable-step BDF with error control (rtol, atol)
  genalpha,  ///< generalized-α (Jansen, Whiting & Hulbert 2000), fixed step dt, ρ∞ = rho_inf
  rk4,       ///< classic explicit Runge–Kutta on the index-1 form, fixed step dt
};

/// "ida", "genalpha", "rk4".
const char* method_name(Method m);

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
  Method method = Method::ida;
  /// Largest step of the fixed-step methods (genalpha, rk4) [s], in (0, dt_out]; unused by ida.
  /// Each output interval (and each stretch up to an input's jump) is split into the fewest
  /// equal steps of at most dt, so outputs fall on steps and are never interpolated: with
  /// dt_out a multiple of dt the step is dt exactly (SolverStats::last_step reports it).
  double dt = 1e-4;
  /// genalpha: spectral radius at infinite frequency, in [0, 1]. 1 damps nothing (the trapezoidal
  /// rule), 0 removes the highest modes within a step; second order for every value.
  double rho_inf = 0.9;
  /// When set, called with the time reached and the steps taken so far in the run, after every
  /// output and every 64 steps between them (for a progress display, which keeps its own pace;
  /// it must not throw).
  std::function<void(double t, long steps)> progress;
};

struct SolverStats {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, linear_setups = 0;
  long nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
  /// Work of making the outputs consistent (AlgebraicSolve): residual evaluations, and Newton
  /// matrices (each two AD Jacobians and a KLU factorisation).
  long output_residual_evals = 0, output_jacobian_evals = 0;
  int outputs = 0;
  double last_step = 0.0;
  std::string to_text() const;
};

/// @throws ParameterError naming the first option that is out of range, its value and the rule.
void check_solver_options(const SolverOptions& options);

/// Called at t_start and at every output time with y(t) and y'(t), every unknown of the model
/// (size dae.full_size(), indexed by dae.find() and dae.output_variables()).
using OutputFn = std::function<void(double t, const double* y, const double* yp)>;

/// Consistent initial values (IDACalcIC: algebraic y and differential y' from the differential y
/// of dae.start()), then integration to t_end with output every dt_out, by options.method.
/// Outputs of every method are consistent: the algebraic y and differential y' solve F = 0 at the
/// output's differential y.
/// @throws ParameterError for invalid options (each names the option, the value and the rule);
///   SolverError when IDA fails: the message gives the time, IDA's return code, the variables
///   with the largest weighted local error and what to change; Interrupted when stop_request is
///   set. Outputs up to the failure have already been delivered. The fixed-step methods throw
///   SolverError when Newton fails (genalpha) or the run diverges (rk4), with the time, the step
///   and what to change.
SolverStats simulate(const Dae& dae, const SolverOptions& options, const OutputFn& output);

struct StaticOptions {
  double time = 0.0;          ///< time at which loads and prescribed motions are evaluated [s]
  double tol = 1e-10;         ///< on max|F(t, y, 0)|, relative to its initial size or 1
  double pseudo_step = 1e-2;  ///< first pseudo-time step Δτ [s], > 0
  int max_iterations = 500;   ///< pseudo-time steps
};

struct StaticResult {
  std::vector<double> y;  ///< every unknown of the model (dae.full_size(), indexed by dae.find())
  int pseudo_steps = 0;   ///< continuation steps taken
  int newton_iterations = 0;   ///< Newton iterations over all steps
  double residual_norm = 0.0;  ///< max |F(t, y, 0)| at y
};

/// Static equilibrium, "where does it settle": y' = 0 (nothing moves) and F(t, y, 0) = 0, from
/// y_guess (a full vector like StaticResult::y; the start values when empty). Newton with KLU
/// inside pseudo-transient continuation: each step is a backward-Euler step of the model's own
/// dynamics, F(t, y, (y − y_prev)/Δτ) = 0, which damps motion, and Δτ grows as the static residual
/// falls (switched evolution relaxation) until the last steps are plain Newton on F(t, y, 0). So
/// the solve lands on the stable equilibrium the motion would reach, not on whichever root is
/// nearest (a pendulum at 170° hangs down).
/// @throws SolverError when the Jacobian is singular (e.g. a free body has no equilibrium) or
///   Newton does not converge, naming the equations with the largest residual.
StaticResult solve_static(const Dae& dae, const StaticOptions& options = {},
                          std::vector<double> y_guess = {});

}  // namespace flexframe
