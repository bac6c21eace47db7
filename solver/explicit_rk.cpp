// Classic RK4 on the index-1 form of F(t, y, y') = 0: the differential unknowns x are the ODE's
// states, and at each stage ẋ = f(t, x) comes from solving F for (algebraic y, differential y')
// given x (AlgebraicSolve, whose factorisation carries over from stage to stage). It resolves
// nothing implicitly, so it is stable only while h·ω ≤ 2√2 ≈ 2.83 for every mode ω of the
// linearised motion: a beam's stiffest (axial, torsion) mode sets its step. It is here to show
// where explicit methods stop, and for non-stiff models where a stage costs one simplified Newton.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/solver/fixed_step.hpp"
#include "newton.hpp"

namespace flexframe::detail {
namespace {

class Rk4 final : public FixedStepMethod {
 public:
  explicit Rk4(const Dae& dae)
      : dae_(dae),
        algebraic_(dae),
        x_(dae.size()),
        xs_(dae.size()),
        u_(dae.size()),
        z_(dae.size()),
        sum_(dae.size()) {}

  void restart(double, const std::vector<double>& y, const std::vector<double>& yp) override {
    const auto& diff = dae_.differential();
    x_ = y;
    z_ = y;
    double largest = 1.0;
    for (int i = 0; i < dae_.size(); ++i) {
      u_[i] = diff[i] ? yp[i] : y[i];
      if (diff[i]) largest = std::max(largest, std::abs(y[i]));
    }
    bound_ = kGrowth * largest;
  }

  void step(double t, double h, SolverStats& stats) override {
    const int n = dae_.size();
    const auto& diff = dae_.differential();
    const long res0 = algebraic_.residual_evals(), jac0 = algebraic_.jacobian_evals();
    // k = f(t_stage, xs_): u_ carries the last stage's (z, ẋ) as the guess; ẋ = u_ afterwards
    auto stage = [&](double ts) {
      try {
        algebraic_.solve(ts, xs_, u_, /*reuse=*/true);
      } catch (const SolverError& e) {
        diverged(t, h, e.what());
      }
    };
    auto advance = [&](double c) {  // xs = x + c·h·ẋ(last stage)
      for (int i = 0; i < n; ++i) xs_[i] = diff[i] ? x_[i] + c * h * u_[i] : x_[i];
    };
    xs_ = x_;
    stage(t);
    for (int i = 0; i < n; ++i) sum_[i] = diff[i] ? u_[i] : 0.0;
    advance(0.5);
    stage(t + 0.5 * h);
    for (int i = 0; i < n; ++i) sum_[i] += diff[i] ? 2.0 * u_[i] : 0.0;
    advance(0.5);
    stage(t + 0.5 * h);
    for (int i = 0; i < n; ++i) sum_[i] += diff[i] ? 2.0 * u_[i] : 0.0;
    advance(1.0);
    stage(t + h);
    for (int i = 0; i < n; ++i) {
      if (!diff[i]) {
        z_[i] = u_[i];
        continue;
      }
      x_[i] += h / 6.0 * (sum_[i] + u_[i]);
      // an unstable run grows geometrically and can stay finite for hundreds of steps (a beam's
      // tip at 1e124 m): a state this far beyond the start's is divergence, not motion
      if (!(std::abs(x_[i]) <= bound_)) {
        std::ostringstream what;
        what << dae_.variable_names()[i] << " = " << x_[i] << ", beyond " << kGrowth
             << " times the largest state at the start";
        diverged(t, h, what.str());
      }
    }
    stats.residual_evals += algebraic_.residual_evals() - res0;
    stats.nonlinear_iterations += algebraic_.residual_evals() - res0;
    stats.jacobian_evals += algebraic_.jacobian_evals() - jac0;
    stats.linear_setups += algebraic_.jacobian_evals() - jac0;
  }

  void state(std::vector<double>& y, std::vector<double>& yp) const override {
    const auto& diff = dae_.differential();
    for (int i = 0; i < dae_.size(); ++i) {
      y[i] = diff[i] ? x_[i] : z_[i];
      yp[i] = diff[i] ? u_[i] : 0.0;
    }
  }

  std::string advice(double) const override {
    return "rk4 is stable only while dt·ω ≤ 2.83 for the fastest mode ω of the model (about "
           "2.8/ω_max; a beam's axial and torsion modes are the fastest): use a smaller --dt, or "
           "--method genalpha or ida, which have no such limit";
  }

 private:
  [[noreturn]] void diverged(double t, double h, const std::string& what) const {
    std::ostringstream s;
    s << "rk4 diverged at t = " << t << " s with dt = " << h << " s (" << what << "); "
      << advice(h);
    throw SolverError(s.str());
  }

  /// A state beyond kGrowth·max(1, the largest |state| at the (re)start) has diverged.
  static constexpr double kGrowth = 1e10;
  const Dae& dae_;
  AlgebraicSolve algebraic_;
  double bound_ = kGrowth;
  std::vector<double> x_, xs_, u_, z_, sum_;
};

}  // namespace

std::unique_ptr<FixedStepMethod> make_rk4(const Dae& dae, const SolverOptions&) {
  return std::make_unique<Rk4>(dae);
}

}  // namespace flexframe::detail
