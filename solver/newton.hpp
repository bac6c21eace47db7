// solver/newton.hpp — Newton's method with KLU on the DAE's sparse pattern (internal to solver/).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/dae.hpp"

namespace flexframe::detail {

struct NewtonSystem {
  /// r = G(u)
  std::function<void(const std::vector<double>& u, std::vector<double>& r)> residual;
  /// values (in dae's CSC order) = dG/du
  std::function<void(const std::vector<double>& u, double* values)> jacobian;
};

struct NewtonOutcome {
  int iterations = 0;
  double residual_norm = 0.0;
};

/// Solves G(u) = 0 from u (updated in place) with a backtracking line search on max|G|; converged
/// when max|G| <= tol·max(1, max|G(u0)|). `what` names the solve in error messages.
/// @throws SolverError on a singular Jacobian or no convergence, naming the largest residuals.
NewtonOutcome newton(const Dae& dae, const NewtonSystem& g, std::vector<double>& u, double tol,
                     int max_iterations, const std::string& what);

/// "name (value)" for the `count` entries of largest magnitude.
std::string largest(const std::vector<std::string>& names, const std::vector<double>& v, int count);

/// Consistent y, y' at t: the algebraic y and the differential y' solve F(t, y, y') = 0 for the
/// given differential y; the algebraic y' come from a second solve at t + δ (IDA's predictor needs
/// them when algebraic variables move fast, e.g. under prescribed motion).
void consistent_initial_values(const Dae& dae, double t, std::vector<double>& y,
                               std::vector<double>& yp);

}  // namespace flexframe::detail
