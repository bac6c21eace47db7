// Generalized-α for the first-order DAE F(t, y, y') = 0 (Jansen, Whiting & Hulbert 2000): the
// first-order form of Chung–Hulbert, with the same spectral properties on the first-order form of
// M·q̈ + C·q̇ + K·q = F, which is what a beam's der(q) = qd and elastic rows are.
//
// For the differential unknowns x, with ẋ their derivatives, a step from t_n to t_n + h solves
//   F(t_n + α_f·h, [x_s, z_s], [ẋ_s]) = 0,
//   x_s = x_n + α_f·(x_{n+1} − x_n),   ẋ_s = ẋ_n + α_m·(ẋ_{n+1} − ẋ_n),
//   x_{n+1} = x_n + h·ẋ_n + γ·h·(ẋ_{n+1} − ẋ_n),
// with α_m = ½·(3 − ρ∞)/(1 + ρ∞), α_f = 1/(1 + ρ∞), γ = ½ + α_m − α_f (second order, and
// unconditionally stable with amplification ρ∞ at h·ω → ∞).
//
// Newton iterates on the stage values y_s = [x_s, z_s]. Eliminating ẋ_{n+1} gives
//   ẋ_s = ẋ_n + cj·(x_s − x_n − α_f·h·ẋ_n),   cj = α_m/(α_f·γ·h),
// so the iteration matrix is dF/dy + cj·dF/dy', exactly Dae::jacobian(t_s, cj, …) with no column
// scaling (iterating on ẋ_{n+1} instead would scale the differential columns by α_f·γ·h). With a
// fixed h, cj stays the same from step to step, so one KLU factorisation serves many steps.
//
// Algebraic unknowns z (no z' in F: index 1) are solved at the stage, as z_s, and carried through
// no recursion. Treating them like x (z_s = z_n + α_f·(z_{n+1} − z_n), iterating on z_{n+1})
// would add the parasitic root −(1 − α_f)/α_f to them: −1 at ρ∞ = 1, so a start-up error or a
// kink would ring undamped in every acceleration and cut force. At the stage they stay an exact
// function of the stage states. Step-end values (outputs) are the projection onto F = 0 at
// x_{n+1} (AlgebraicSolve, as IDA's outputs): consistent, and second order since x_{n+1} is.
// The projection does not feed back: the method's own ẋ_{n+1} is its history, as the recursion
// needs for its spectral properties.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/solver/fixed_step.hpp"
#include "newton.hpp"

namespace flexframe::detail {
namespace {

/// Newton's target backward error per stage: 1e-3·rtol, as IDA's output projection (a relative
/// state error a thousand times below the one asked for), and at least 1e-12, above the rounding
/// floor of a beam's elastic rows (E·I next to unit rows). The fixed 1e-12 of before cost the
/// undamped thesis beam 5.5 residuals per step at rtol 1e-7, 1e-10 costs 4.9 (same history).
double stage_tolerance(double rtol) {
  return std::max(1e-12, 1e-3 * rtol);
}

class GenAlpha final : public FixedStepMethod {
 public:
  GenAlpha(const Dae& dae, double rho_inf, double rtol)
      : dae_(dae),
        tol_(stage_tolerance(rtol)),
        newton_(dae),
        ws_(dae.make_workspace()),
        alpha_m_(0.5 * (3.0 - rho_inf) / (1.0 + rho_inf)),
        alpha_f_(1.0 / (1.0 + rho_inf)),
        gamma_(0.5 + alpha_m_ - alpha_f_),
        x_(dae.size()),
        xd_(dae.size()),
        ys_(dae.size()),
        yps_(dae.size()),
        guess_(dae.size()) {}

  void restart(double, const std::vector<double>& y, const std::vector<double>& yp) override {
    x_ = y;
    xd_ = yp;
    ys_ = y;  // the algebraic unknowns' first guess
  }

  void step(double t, double h, SolverStats& stats) override {
    const int n = dae_.size();
    const auto& diff = dae_.differential();
    const double ts = t + alpha_f_ * h, cj = alpha_m_ / (alpha_f_ * gamma_ * h);
    auto stage_derivative = [&](const std::vector<double>& u) {
      for (int i = 0; i < n; ++i)
        yps_[i] = diff[i] ? xd_[i] + cj * (u[i] - x_[i] - alpha_f_ * h * xd_[i]) : 0.0;
    };
    NewtonSystem g;
    g.residual = [&](const std::vector<double>& u, std::vector<double>& r) {
      stage_derivative(u);
      ++stats.residual_evals;
      dae_.residual(ts, u.data(), yps_.data(), r.data(), ws_);
    };
    g.jacobian = [&](const std::vector<double>& u, double* values) {
      stage_derivative(u);
      ++stats.jacobian_evals;
      ++stats.linear_setups;
      dae_.jacobian(ts, cj, u.data(), yps_.data(), values, ws_);
    };
    // predictor ẋ_{n+1} = ẋ_n; the algebraic unknowns start from the last stage
    for (int i = 0; i < n; ++i)
      if (diff[i]) ys_[i] = x_[i] + alpha_f_ * h * xd_[i];
    guess_ = ys_;
    const long before = stats.residual_evals;
    // the factorisation of an earlier step serves while cj is the same; the last step of an output
    // interval differs from dt by rounding only (the simplified iteration checks convergence)
    bool ok = std::abs(cj - cj_factored_) <= 1e-6 * cj &&
              newton_.solve_simplified(g, ys_, tol_, tol_, 8).converged;
    if (!ok) {
      ys_ = guess_;
      const NewtonOutcome out = newton_.solve(g, ys_, tol_, 30);
      cj_factored_ = cj;
      if (!out.converged) {
        ++stats.nonlinear_failures;
        std::vector<double> r(n);
        g.residual(ys_, r);
        std::ostringstream s;
        s << "genalpha: Newton failed at t = " << t << " s with dt = " << h
          << " s: " << out.failure;
        if (out.singular_column >= 0)
          s << " (" << dae_.variable_names()[out.singular_column] << " is not determined)";
        s << "; largest residuals: " << largest(dae_.equation_names(), r, 5) << "; " << advice(h);
        throw SolverError(s.str());
      }
    }
    stats.nonlinear_iterations += stats.residual_evals - before;
    stage_derivative(ys_);  // the line search's last residual may have been at a trial point
    for (int i = 0; i < n; ++i) {
      if (!diff[i]) continue;
      xd_[i] += (yps_[i] - xd_[i]) / alpha_m_;  // ẋ_{n+1} from ẋ_s
      x_[i] += (ys_[i] - x_[i]) / alpha_f_;     // x_{n+1} from x_s
    }
  }

  void state(std::vector<double>& y, std::vector<double>& yp) const override {
    const auto& diff = dae_.differential();
    for (int i = 0; i < dae_.size(); ++i) {
      y[i] = diff[i] ? x_[i] : ys_[i];
      yp[i] = diff[i] ? xd_[i] : 0.0;
    }
  }

  std::string advice(double) const override {
    return "use a smaller --dt (the motion may change faster than a step resolves), or --method "
           "ida";
  }

 private:
  const Dae& dae_;
  const double tol_;  ///< stage backward error aimed at
  KluNewton newton_;
  Dae::Workspace ws_;
  const double alpha_m_, alpha_f_, gamma_;
  double cj_factored_ = 0.0;  ///< cj of the factorisation newton_ holds (0: none usable)
  std::vector<double> x_, xd_, ys_, yps_, guess_;
};

}  // namespace

std::unique_ptr<FixedStepMethod> make_genalpha(const Dae& dae, const SolverOptions& o) {
  return std::make_unique<GenAlpha>(dae, o.rho_inf, o.rtol);
}

}  // namespace flexframe::detail
