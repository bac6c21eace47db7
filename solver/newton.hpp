// solver/newton.hpp — Newton's method with KLU on the DAE's sparse pattern (internal to solver/).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flexframe/core/dae.hpp"

namespace flexframe::detail {

struct NewtonSystem {
  /// r = G(u)
  std::function<void(const std::vector<double>& u, std::vector<double>& r)> residual;
  /// values (in dae's CSC order) = dG/du
  std::function<void(const std::vector<double>& u, double* values)> jacobian;
  /// Optional, per equation: the size of the terms from variables held fixed (not in u), added
  /// to the row sizes of the backward error; filled by `jacobian`.
  const std::vector<double>* fixed_terms = nullptr;
};

struct NewtonOutcome {
  bool converged = false;
  int iterations = 0;
  double residual_norm = 0.0;  ///< max |G| at the returned u
  std::string failure;         ///< why it stopped, when not converged
  int singular_column = -1;    ///< KLU's singular column when the Jacobian is singular
};

struct SimplifiedOutcome {
  bool converged = false;
  double stalled_at = 0.0;  ///< the backward error it stalled at (its rounding floor), or 0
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
  /// Newton iterations with the factorisation of the last solve() (no new Jacobian), until the
  /// backward error is at most `tol`. When an iteration no longer halves it, that is its
  /// rounding floor: converged if within floor_limit. Not converged if there is no
  /// factorisation.
  SimplifiedOutcome solve_simplified(const NewtonSystem& g, std::vector<double>& u, double tol,
                                     double floor_limit, int max_iterations);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The algebraic y and the differential y' of F(t, y, y') = 0 for given differential y.
class AlgebraicSolve {
 public:
  explicit AlgebraicSolve(const Dae& dae);
  /// u holds y_j (algebraic j) and y'_j (differential j), updated in place; with `reuse`, the
  /// last factorisation is tried first. @throws SolverError naming the largest residuals.
  void solve(double time, const std::vector<double>& y_diff, std::vector<double>& u, bool reuse);
  /// Makes (y, y') consistent at t, keeping the differential y.
  void project(double t, std::vector<double>& y, std::vector<double>& yp);
  /// The normwise backward error solve() aims at: `target` with the last factorisation, a tenth
  /// of it with fresh Jacobians. Default 1e-13, the rounding level of small models; an output
  /// projection needs only well below the integration error (ida_solver.cpp), and the rounding
  /// floor rises with the model's size.
  void set_tolerance(double target) { tol_ = target; }
  /// Evaluations so far, for SolverStats: residuals, and Newton matrices (two AD Jacobians each).
  long residual_evals() const { return residual_evals_; }
  long jacobian_evals() const { return jacobian_evals_; }

 private:
  /// fixed_ from the last Newton matrix's ∂F/∂y (jy_) of the differential columns and y_diff.
  void fixed_terms(const std::vector<double>& y_diff);

  long residual_evals_ = 0, jacobian_evals_ = 0;
  const Dae& dae_;
  KluNewton newton_;
  Dae::Workspace ws_;
  std::vector<double> y_, yp_, j1_, jy_, u_, u0_, fixed_;
  double tol_ = 1e-13;
  double floor_ = 0.0;  ///< backward error the last simplified solves stalled at, decaying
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
