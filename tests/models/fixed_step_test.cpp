// The fixed-step integrators (SolverOptions::method): generalized-α's order, its damping of the
// highest modes by ρ∞ and its treatment of the algebraic unknowns, against the closed form of a
// damped linear oscillator; RK4's order, and its stability limit on the thesis beam against
// 2√2/ω_max of the discretised beam's own K and m_ff; the options' checks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <iostream>
#include <memory>

#include "flexframe/components/beam/invariants.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/time_function.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::HasSubstr;

/// m·s̈ + d·ṡ + c·s = 0 from s(0) = s0, ṡ(0) = 0: a Prismatic with spring and damper carrying a
/// RigidBody. Its states are slider.s and slider.v; the acceleration slider.a, the axis force
/// slider.f and every node's kinematics are algebraic.
struct Oscillator {
  double m, c, d, s0;
  std::unique_ptr<Model> model = std::make_unique<Model>();
  Dae dae;
  Oscillator(double m_, double c_, double d_, double s0_, TimeFunction drive = {})
      : m(m_), c(c_), d(d_), s0(s0_), dae(build(*model, m_, c_, d_, s0_, drive)) {}
  static Dae build(Model& model, double m, double c, double d, double s0,
                   const TimeFunction& drive) {
    auto& world = model.add<World>("world");
    Prismatic::Params s;
    s.n = Vec3d(1.0, 0.0, 0.0);
    s.axis.c = c;
    s.axis.d = d;
    s.axis.start = s0;
    s.axis.drive = drive;
    auto& slider = model.add<Prismatic>("slider", s);
    RigidBody::Params b;
    b.mass.m = m;
    b.mass.r_CM = Vec3d::Zero();
    b.mass.I = Mat3d::Identity() * 1e-3;
    auto& body = model.add<RigidBody>("body", b);
    model.connect(world.frame_b, slider.frame_a);
    model.connect(slider.frame_b, body.frame_a);
    return assemble(model);
  }
  /// The closed form (underdamped): s(t) and s̈(t).
  double s(double t) const {
    const double w0 = std::sqrt(c / m), zeta = d / (2.0 * std::sqrt(c * m));
    const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
    return s0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
  }
  double v(double t) const {
    const double w0 = std::sqrt(c / m), zeta = d / (2.0 * std::sqrt(c * m));
    const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
    return -s0 * w0 * w0 / wd * std::exp(-zeta * w0 * t) * std::sin(wd * t);
  }
  double a(double t) const { return -(c * s(t) + d * v(t)) / m; }
};

SolverOptions fixed_step(Method method, double dt, double t_end, double dt_out) {
  SolverOptions o;
  o.method = method;
  o.dt = dt;
  o.t_end = t_end;
  o.dt_out = dt_out;
  return o;
}

/// Largest error of slider.s and of slider.a over the outputs, relative to s0 and to c·s0/m.
std::pair<double, double> errors(const Oscillator& osc, const SolverOptions& o) {
  const auto tr = test::simulate_into_memory(osc.dae, o);
  double es = 0.0, ea = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    es = std::max(es, std::abs(tr("slider.s", k) - osc.s(tr.t[k])) / osc.s0);
    ea = std::max(ea, std::abs(tr("slider.a", k) - osc.a(tr.t[k])) / (osc.c * osc.s0 / osc.m));
  }
  return {es, ea};
}

// 2 Hz, ζ = 0.05, 2 s: ω0·h = 0.05 … 0.006, the asymptotic range, where the next term of the
// error changes the observed order by O(ω0·h) < 0.05; errors (≥ 1e-7) stay far above the Newton
// tolerance (backward error 1e-12). The window 1.8 … 2.2 is the brief's, and wide enough for the
// maximum over a 0.02 s output grid moving between halvings.
TEST(GenAlpha, ConvergesAtSecondOrderInStatesAndAlgebraicUnknowns) {
  const double w0 = 2.0 * 3.14159265358979323846 * 2.0;
  const Oscillator osc(1.0, w0 * w0, 2.0 * 0.05 * w0, 0.01);
  for (double rho : {0.0, 0.6, 1.0}) {
    std::vector<std::pair<double, double>> e;
    for (double dt : {4e-3, 2e-3, 1e-3, 5e-4}) {
      SolverOptions o = fixed_step(Method::genalpha, dt, 2.0, 2e-2);
      o.rho_inf = rho;
      e.push_back(errors(osc, o));
    }
    for (std::size_t k = 1; k < e.size(); ++k) {
      const double order_s = std::log2(e[k - 1].first / e[k].first);
      const double order_a = std::log2(e[k - 1].second / e[k].second);
      std::cout << "rho_inf " << rho << ", halving " << k << ": error of s " << e[k].first
                << " (order " << order_s << "), of a " << e[k].second << " (order " << order_a
                << ")\n";
      EXPECT_GT(order_s, 1.8) << "rho_inf " << rho << ", halving " << k;
      EXPECT_LT(order_s, 2.2) << "rho_inf " << rho << ", halving " << k;
      // the acceleration is algebraic: solved at the stage, projected at the step's end, it is
      // as accurate as the states (a recursion through it would cost an order or ring)
      EXPECT_GT(order_a, 1.8) << "rho_inf " << rho << ", halving " << k;
      EXPECT_LT(order_a, 2.2) << "rho_inf " << rho << ", halving " << k;
    }
  }
}

// Outputs are projected onto F = 0: the axis force and the acceleration follow from the same
// row's states exactly (to the projection's backward error 1e-13 on terms of size c·s0 = 1.6).
TEST(GenAlpha, OutputsAreConsistentWithTheirStates) {
  const double w0 = 2.0 * 3.14159265358979323846 * 2.0;
  const Oscillator osc(1.0, w0 * w0, 2.0 * 0.05 * w0, 0.01);
  SolverOptions o = fixed_step(Method::genalpha, 1e-2, 1.0, 5e-2);
  o.rho_inf = 0.5;
  const auto tr = test::simulate_into_memory(osc.dae, o);
  ASSERT_EQ(tr.t.size(), 21u);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double f = -osc.c * tr("slider.s", k) - osc.d * tr("slider.v", k);
    EXPECT_NEAR(tr("slider.f", k), f, 1e-11);
    EXPECT_NEAR(tr("slider.a", k), f / osc.m, 1e-11);
  }
  // five steps per output interval of 0.05 s at dt = 0.01 s
  EXPECT_EQ(tr.stats.steps, 100);
  EXPECT_NEAR(tr.stats.last_step, 1e-2, 1e-15);  // 0.05/5, rounded
}

TEST(GenAlpha, OutputEveryStepReusesTheProjectionsNewtonMatrix) {
  // An output at every step of a damped beam: the projection starts from the last two outputs'
  // extrapolated algebraic unknowns, within O(dt²) of the answer, so one factorisation serves
  // several outputs. From generalized-α's own algebraic values (held at the stage
  // t_n + (1 − α_f)·h, an O(h) error) it took 1787 Newton matrices for these 1001 outputs, 238
  // now (rtol 1e-6: the projection's target 1e-9).
  auto a = test::assemble_named("ForceXZTorqueXZ", {{"material_damping", 1.0}, {"zeta", 0.012921}});
  SolverOptions o = fixed_step(Method::genalpha, 1e-4, 0.1, 1e-4);
  const auto tr = test::simulate_into_memory(a.dae, o);
  ASSERT_EQ(tr.t.size(), 1001u);
  EXPECT_LE(tr.stats.output_jacobian_evals, 0.5 * 1001);
}

/// Generalized-α's amplification matrix on ẏ = λ·y, an independent statement of the recursion:
/// rows ẏ_{n+αm} = λ·y_{n+αf} and the γ update, in (y, h·ẏ), with λ·h given.
Eigen::Matrix2cd amplification(double rho_inf, std::complex<double> lambda_h) {
  const double am = 0.5 * (3.0 - rho_inf) / (1.0 + rho_inf), af = 1.0 / (1.0 + rho_inf);
  const double g = 0.5 + am - af;
  Eigen::Matrix2cd L, R;  // L·[y1, h·ẏ1] = R·[y0, h·ẏ0]
  L << -lambda_h * af, am, 1.0, -g;
  R << lambda_h * (1.0 - af), -(1.0 - am), 1.0, 1.0 - g;
  return L.inverse() * R;
}

double spectral_radius(double rho_inf, std::complex<double> lambda_h) {
  const Eigen::Vector2cd ev = amplification(rho_inf, lambda_h).eigenvalues();
  return std::max(std::abs(ev(0)), std::abs(ev(1)));
}

// A stiff undamped mode, ω·h = 1000. The oscillator from s0 at rest is Re(η·[1, iω]) with η the
// mode of λ = iω, η(0) = s0, η'(0) = iω·s0; generalized-α advances η by the amplification matrix
// (the recursion is linear and acts mode by mode). The run must give that s and v (to 1e-9 of
// s0 and of ω·s0: the stage solves' backward error 1e-12 on terms of size c·(|s| + 1), over 40
// steps). Then the physics: ρ∞ = 1 keeps the energy (the trapezoidal rule conserves a linear
// system's quadratic energy exactly), ρ∞ < 1 removes it at the rate of the spectral radius,
// which tends to ρ∞ as ω·h → ∞, like 1/√(ω·h) (0.913 for ρ∞ = 0.9 at ω·h = 1000).
TEST(GenAlpha, RhoInfBelowOneDampsTheHighestModeAndOneDoesNot) {
  const double w = 1e5, h = 1e-2, s0 = 1e-3;
  const Oscillator osc(1.0, w * w, 0.0, s0);
  const int steps = 40;
  for (double rho : {0.0, 0.5, 0.9, 1.0}) {
    // the parameters give the spectral radius ρ∞ in the limit (1e-3: 1/√(ω·h) = 1e-4 at 1e8)
    EXPECT_NEAR(spectral_radius(rho, {0.0, 1e8}), rho, 1e-3);
    SolverOptions o = fixed_step(Method::genalpha, h, steps * h, steps * h);
    o.rho_inf = rho;
    const auto tr = test::simulate_into_memory(osc.dae, o);
    ASSERT_EQ(tr.t.size(), 2u);
    const std::complex<double> iwh(0.0, w * h);
    Eigen::Vector2cd eta(s0, iwh * s0);  // (η, h·η')
    const Eigen::Matrix2cd A = amplification(rho, iwh);
    for (int k = 0; k < steps; ++k) eta = A * eta;
    // y = Re(η·[1, iω]): s = Re(η), v = Re(iω·η)
    const double s_expected = eta(0).real(), v_expected = (iwh / h * eta(0)).real();
    EXPECT_NEAR(tr("slider.s", 1), s_expected, 1e-9 * s0) << "rho_inf " << rho;
    EXPECT_NEAR(tr("slider.v", 1), v_expected, 1e-9 * w * s0) << "rho_inf " << rho;
    auto energy = [&](double s, double v) { return 0.5 * osc.c * s * s + 0.5 * osc.m * v * v; };
    const double ratio =
        energy(tr("slider.s", 1), tr("slider.v", 1)) / energy(tr("slider.s", 0), tr("slider.v", 0));
    if (rho == 1.0) {
      EXPECT_NEAR(ratio, 1.0, 1e-9);
    } else {
      EXPECT_LT(ratio, 1e-2) << "rho_inf " << rho;  // 0.913^80 = 7e-4: damped, not kept
    }
  }
}

// A drive force that jumps inside an output interval and between steps (t0 = 0.3037 s): the run
// cuts its steps there and restarts from consistent values, so the order stays 2 (a step across
// the jump would fall to first order). From rest, s(t) = (F/c)·(1 − the free response of unit
// s0 at t − t0). The window as in the smooth case.
TEST(GenAlpha, KeepsSecondOrderAcrossAnInputJump) {
  const double w0 = 2.0 * 3.14159265358979323846 * 2.0, F = 3.0, t0 = 0.3037;
  const Oscillator osc(1.0, w0 * w0, 2.0 * 0.05 * w0, 0.0, TimeFunction::step(F, t0));
  const Oscillator unit(1.0, w0 * w0, 2.0 * 0.05 * w0, 1.0);
  std::vector<double> e;
  for (double dt : {2e-3, 1e-3, 5e-4}) {
    const auto tr =
        test::simulate_into_memory(osc.dae, fixed_step(Method::genalpha, dt, 1.0, 2e-2));
    double worst = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const double t = tr.t[k];
      const double exact = t <= t0 ? 0.0 : F / osc.c * (1.0 - unit.s(t - t0));
      worst = std::max(worst, std::abs(tr("slider.s", k) - exact) / (F / osc.c));
    }
    e.push_back(worst);
  }
  for (std::size_t k = 1; k < e.size(); ++k) {
    const double order = std::log2(e[k - 1] / e[k]);
    std::cout << "across the jump, halving " << k << ": error " << e[k] << " (order " << order
              << ")\n";
    EXPECT_GT(order, 1.8) << "halving " << k;
    EXPECT_LT(order, 2.2) << "halving " << k;
  }
}

// Classic RK4: fourth order on the same oscillator (ω0·h ≤ 0.1, errors ≥ 1e-10 above the
// stage solves' backward error 1e-13); 3.6 … 4.4 as for genalpha's window, scaled by the order.
TEST(Rk4, ConvergesAtFourthOrder) {
  const double w0 = 2.0 * 3.14159265358979323846 * 2.0;
  const Oscillator osc(1.0, w0 * w0, 2.0 * 0.05 * w0, 0.01);
  std::vector<double> e;
  for (double dt : {8e-3, 4e-3, 2e-3})
    e.push_back(errors(osc, fixed_step(Method::rk4, dt, 2.0, 4e-2)).first);
  for (std::size_t k = 1; k < e.size(); ++k) {
    const double order = std::log2(e[k - 1] / e[k]);
    std::cout << "rk4, halving " << k << ": error " << e[k] << " (order " << order << ")\n";
    EXPECT_GT(order, 3.6) << "halving " << k;
    EXPECT_LT(order, 4.4) << "halving " << k;
  }
}

/// ω_max of the discretised clamped beam of a thesis model, from its own parameters:
/// K·φ = ω²·m_ff·φ on the invariants of the same BeamSpec (node 1 clamped), dense.
double beam_omega_max(const ParamValues& p) {
  BeamSpec b;
  b.L = p("L");
  b.nelm = p.count("nelm");
  b.E = p("E");
  b.G = p("G");
  b.rho = p("rho");
  b.section = CrossSection::rectangle(p("h"), p("w"));
  const FlexibleInvariants inv = beam_invariants(b);
  const Eigen::MatrixXd K(inv.K), M(inv.mff);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K, M, Eigen::EigenvaluesOnly);
  return std::sqrt(eig.eigenvalues().maxCoeff());
}

// RK4's stability bound on the imaginary axis is h·ω = 2√2: the undamped thesis beam's stiffest
// mode sets it. Bisection on dt over 0.01 s (a few thousand steps): a run is unstable when it
// fails or its tip has moved by more than 1 m (the static deflection under these loads is a few
// cm). Just above the bound |R| ≈ 1 + 7.1·ε per step, so the finite run and threshold bias the
// limit upward by about ln(1 m / the mode's initial amplitude)/(7.1·steps) ≲ 0.3 %; the loads'
// own stiffness (1e3 N against E·A/l ≈ 1e9 N/m) and the small deflection shift ω_max by far
// less. So 2 % holds with room (the brief asked for 10 %).
TEST(Rk4, StabilityLimitOnTheUndampedBeamIsTwoRootTwoOverOmegaMax) {
  const test::Params sets{{"zeta", 0.0}};
  const ModelSpec& spec = find_model("ForceXZTorqueXZ");
  const double w_max = beam_omega_max(resolve_params(spec, sets));
  auto a = test::assemble_named("ForceXZTorqueXZ", sets);
  const int tip[3] = {a.dae.find("beam.frame_b.r_0[1]"), a.dae.find("beam.frame_b.r_0[2]"),
                      a.dae.find("beam.frame_b.r_0[3]")};
  const double t_end = 1e-2;
  auto stable = [&](double dt) {
    std::vector<double> first, last;
    try {
      simulate(a.dae, fixed_step(Method::rk4, dt, t_end, t_end),
               [&](double, const double* y, const double*) {
                 (first.empty() ? first : last) = {y[tip[0]], y[tip[1]], y[tip[2]]};
               });
    } catch (const SolverError&) {
      return false;
    }
    double moved = 0.0;
    for (int i = 0; i < 3; ++i) moved = std::max(moved, std::abs(last[i] - first[i]));
    return std::isfinite(moved) && moved < 1.0;
  };
  // the step taken: t_end in the fewest equal steps of at most dt
  auto step = [&](double dt) { return t_end / std::ceil(t_end / dt - 1e-9); };
  double lo = 2.0 / w_max, hi = 4.0 / w_max;
  ASSERT_TRUE(stable(lo));
  ASSERT_FALSE(stable(hi));
  // the steps taken are t_end/N: bisect until lo and hi are neighbours (0.3 % apart at N ≈ 390)
  while (hi - lo > 1e-4 * lo) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  const double limit = 0.5 * (step(lo) + step(hi)), bound = 2.0 * std::sqrt(2.0) / w_max;
  std::cout << "omega_max " << w_max << " rad/s, 2*sqrt(2)/omega_max " << bound
            << " s, measured RK4 limit " << limit << " s (stable " << step(lo) << " s, unstable "
            << step(hi) << " s, ratio " << limit / bound << ")\n";
  EXPECT_NEAR(limit / bound, 1.0, 0.02);
}

TEST(FixedStepOptions, AreCheckedWithTheOptionTheValueAndTheRule) {
  const double w0 = 1.0;
  const Oscillator osc(1.0, w0 * w0, 0.0, 0.01);
  auto message = [&](const SolverOptions& o) {
    try {
      simulate(osc.dae, o, [](double, const double*, const double*) {});
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SolverOptions o = fixed_step(Method::genalpha, 2e-2, 1.0, 1e-2);
  EXPECT_THAT(message(o), HasSubstr("solver.dt (--dt): the step of genalpha must be"));
  EXPECT_THAT(message(o), HasSubstr("at most dt_out = 0.01 s"));
  o.dt = 0.0;
  EXPECT_THAT(message(o), HasSubstr("(got 0)"));
  o.dt = 1e-3;
  o.rho_inf = 1.5;
  EXPECT_THAT(message(o), HasSubstr("solver.rho_inf (--rho-inf)"));
  EXPECT_THAT(message(o), HasSubstr("[0, 1]"));
  o.rho_inf = 0.5;
  o.max_steps = 10;
  EXPECT_THAT(message(o), HasSubstr("max_steps = 10"));
  // ida does not use dt: a dt above dt_out is no error there
  o = fixed_step(Method::ida, 1.0, 1.0, 1e-2);
  EXPECT_EQ(message(o), "no error");
}

}  // namespace
}  // namespace flexframe
