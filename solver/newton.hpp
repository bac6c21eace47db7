// solver/newton.hpp — Newton's method with KLU on the DAE's sparse pattern (internal to solver/).
#pragma once

#include <functional>
#include <memory>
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
  bool converged = false;
  int iterations = 0;
  double residual_norm = 0.0;  ///< max |G| at the returned u
  std::string failure;         ///< why it stopped, when not converged
  int singular_column = -1;    ///< KLU's singular column when the Jacobian is singular
};

/// Newton with KLU on the pattern of one Dae; the KLU objects are made once and reused.
class KluNewton {
 public:
  explicit KluNewton(const Dae& dae);
  ~KluNewton();
  /// Solves G(u) = 0 from u (updated in place) with a backtracking line search on the residuals
  /// scaled by their rows. Converged when the normwise backward error
  /// max_i |G_i| / Σ_j |∂G_i/∂u_j|·(|u_j| + 1) is at most `tol` — independent of the units of the
  /// equations — or when a full Newton step changes no unknown by more than 2e-14·max(|u|, 1).
  /// Never throws for a singular Jacobian or non-convergence: the outcome says so.
  NewtonOutcome solve(const NewtonSystem& g, std::vector<double>& u, double tol,
                      int max_iterations);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "name (value)" for the `count` entries of largest magnitude.
std::string largest(const std::vector<std::string>& names, const std::vector<double>& v, int count);

/// Consistent y, y' at t: the algebraic y and the differential y' solve F(t, y, y') = 0 for the
/// given differential y; the algebraic y' come from a second solve at t + δ (IDA's predictor needs
/// them when algebraic variables move fast, e.g. under prescribed motion).
/// @throws SolverError naming the largest residuals when Newton fails.
void consistent_initial_values(const Dae& dae, double t, std::vector<double>& y,
                               std::vector<double>& yp);

}  // namespace flexframe::detail
