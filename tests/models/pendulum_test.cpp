// Pendulum: period against the exact elliptic-integral value, energy conservation read from the
// frame outputs, direction and ordering independence, and the static solve.
#include <gtest/gtest.h>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kG = 9.81, kDeg = 3.14159265358979323846 / 180.0;

double exact_period(double phi0_deg, double L = 1.0) {
  return 4.0 * std::sqrt(L / kG) * test::elliptic_K(std::sin(0.5 * phi0_deg * kDeg));
}

class PendulumPeriod : public ::testing::TestWithParam<double> {};

TEST_P(PendulumPeriod, MatchesEllipticIntegralTo1em6) {
  const double phi0 = GetParam();
  const double T = exact_period(phi0);
  auto a = test::assemble_named("Pendulum", {{"phi0", phi0}});
  const auto tr = test::simulate_into_memory(a.dae, test::tight(2.3 * T, 1e-3));
  const auto crossings =
      test::downward_zero_crossings(tr.t, tr.series("rev.phi"), tr.series("rev.w"));
  ASSERT_GE(crossings.size(), 2u);
  for (std::size_t k = 1; k < crossings.size(); ++k)
    EXPECT_NEAR((crossings[k] - crossings[k - 1]) / T, 1.0, 1e-6) << "period " << k;
  // the first downward crossing comes a quarter period after release from rest
  EXPECT_NEAR(crossings[0] / (0.25 * T), 1.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(ReleaseAngles, PendulumPeriod, ::testing::Values(10.0, 60.0, 170.0));

TEST(Pendulum, EnergyFromFrameOutputsIsConserved) {
  auto a = test::assemble_named("Pendulum", {{"phi0", 120.0}});
  const auto tr = test::simulate_into_memory(a.dae, test::tight(10.0, 1e-3));
  const Vec3d r_cm(0.0, -1.0, 0.0);
  double e0 = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    // centre of mass from the body's frame: r = r_0 + Tᵀ·r_CM, v = v_0 + Tᵀ·(w × r_CM)
    const test::FrameState f = test::frame_state(tr, "body.frame_a", k);
    const Vec3d &r0 = f.r, &v0 = f.v, &w = f.w;
    const Mat3d& T = f.T;
    const Vec3d r = r0 + T.transpose() * r_cm, v = v0 + T.transpose() * w.cross(r_cm);
    const double e = 0.5 * v.squaredNorm() + kG * r(1);
    if (k == 0) e0 = e;
    worst = std::max(worst, std::abs(e - e0));
  }
  // relative to m·g·L. IDA controls the local error of the states (rtol 1e-10); over ~7 periods
  // (~2000 steps) the global error of the energy grows to a few 1e-8, a wrong term gives 1e-2
  EXPECT_LT(worst / kG, 1e-7);
}

TEST(Pendulum, ReversedConnectionsGiveTheSameMotion) {
  auto a = test::assemble_named("Pendulum", {{"phi0", 60.0}});
  auto b = test::assemble_named("ReversedPendulum", {{"phi0", 60.0}});
  const auto ta = test::simulate_into_memory(a.dae, test::tight(5.0, 1e-3));
  const auto tb = test::simulate_into_memory(b.dae, test::tight(5.0, 1e-3));
  ASSERT_EQ(ta.t.size(), tb.t.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < ta.t.size(); ++k)
    worst = std::max(worst, std::abs(ta("rev.phi", k) - tb("rev.phi", k)));
  EXPECT_LE(worst, 1e-9);
}

/// The same pendulum under other names, so the canonical (by-name) order of the DAE differs.
struct Renamed {
  Model m;
  Dae dae;
  Renamed() : dae(build()) {}
  Dae build() {
    auto& world = m.add<World>("a_world");
    Revolute::Params rp;
    rp.axis.start = 60.0 * kDeg;
    auto& rev = m.add<Revolute>("b_rev", rp);
    RigidBody::Params bp;
    bp.mass.r_CM = Vec3d(0, -1, 0);
    bp.mass.I = Mat3d::Zero();
    auto& body = m.add<RigidBody>("c_body", bp);
    m.connect(world.frame_b, rev.frame_a);
    m.connect(rev.frame_b, body.frame_a);
    return assemble(m);
  }
};

TEST(Pendulum, PermutedDaeAgreesToTheSolverTolerance) {
  auto a = test::assemble_named("Pendulum", {{"phi0", 60.0}});
  Renamed b;
  ASSERT_NE(a.dae.variable_names()[0].substr(0, 4), b.dae.variable_names()[0].substr(0, 4));
  const auto ta = test::simulate_into_memory(a.dae, test::tight(5.0, 1e-3));
  const auto tb = test::simulate_into_memory(b.dae, test::tight(5.0, 1e-3));
  double worst = 0.0;
  for (std::size_t k = 0; k < ta.t.size(); ++k)
    worst = std::max(worst, std::abs(ta("rev.phi", k) - tb("b_rev.phi", k)));
  // two valid solutions at rtol 1e-10 differ by about their global error after 2 periods
  // (a few 1e-8), not by rounding only; a permutation bug would show at order 1
  EXPECT_LT(worst, 1e-7);
}

/// Pendulum with a torsion spring c and a constant drive torque τ about the hinge.
struct SprungPendulum {
  Model m;
  Dae dae;
  static constexpr double c = 5.0, tau = 3.0, L = 1.0, mass = 1.0;
  explicit SprungPendulum(double damping) : dae(build(damping)) {}
  Dae build(double damping) {
    auto& world = m.add<World>("world");
    Revolute::Params rp;
    rp.axis.c = c;
    rp.axis.d = damping;
    rp.axis.drive = TimeFunction::constant(tau);
    auto& rev = m.add<Revolute>("rev", rp);
    RigidBody::Params bp;
    bp.mass.m = mass;
    bp.mass.r_CM = Vec3d(0, -L, 0);
    bp.mass.I = Mat3d::Zero();
    auto& body = m.add<RigidBody>("body", bp);
    m.connect(world.frame_b, rev.frame_a);
    m.connect(rev.frame_b, body.frame_a);
    return assemble(m);
  }
  /// τ − c·φ − m·g·L·sin φ = 0 by bisection on [0, π/2]
  static double equilibrium() {
    double lo = 0.0, hi = 1.5707963267948966;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (tau - c * mid - mass * kG * L * std::sin(mid) > 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

TEST(PendulumStatic, SpringAndDriveTorqueBalanceGravity) {
  SprungPendulum p(0.0);
  const StaticResult s = solve_static(p.dae);
  EXPECT_NEAR(s.y[p.dae.find("rev.phi")], SprungPendulum::equilibrium(), 1e-12);
  EXPECT_NEAR(s.y[p.dae.find("rev.tau")],
              SprungPendulum::tau - SprungPendulum::c * s.y[p.dae.find("rev.phi")], 1e-10);
}

TEST(PendulumStatic, DampedMotionSettlesWhereTheStaticSolveSays) {
  SprungPendulum p(2.0);
  SolverOptions o;
  o.t_end = 30.0;
  o.rtol = 1e-9;
  o.atol = 1e-11;
  const auto tr = test::simulate_into_memory(p.dae, o);
  // damping ratio ≈ 0.3: after 30 s the transient has decayed by ~e^-25
  EXPECT_NEAR(tr("rev.phi", tr.t.size() - 1), SprungPendulum::equilibrium(), 1e-7);
}

TEST(PendulumStatic, PendulumNearlyUpsideDownSettlesHangingDown) {
  // Newton alone would find the unstable equilibrium at 180°; the continuation follows the motion
  auto a = test::assemble_named("Pendulum", {{"phi0", 170.0}});
  const StaticResult s = solve_static(a.dae);
  EXPECT_NEAR(std::remainder(s.y[a.dae.find("rev.phi")], 2 * 3.14159265358979323846), 0.0, 1e-9);
}

TEST(PendulumStatic, ChainOfTwentyLinksHangsStraight) {
  auto a = test::assemble_named("PendulumChain", {{"n", 20.0}});
  const StaticResult s = solve_static(a.dae);
  for (int i = 1; i <= 20; ++i) {
    const std::string rev = "rev" + std::to_string(i);
    EXPECT_NEAR(s.y[a.dae.find(rev + ".phi")], 0.0, 1e-9) << rev;
  }
  // the world holds up all twenty masses: the cut force on rev1 at frame_a is +20·m·g along y
  EXPECT_NEAR(s.y[a.dae.find("rev1.frame_a.f[2]")], 20.0 * kG, 1e-8);
}

TEST(PendulumStatic, FreeBodyHasNoEquilibrium) {
  auto a = test::assemble_named("FreeFall");
  EXPECT_THROW(solve_static(a.dae), SolverError);
}

}  // namespace
}  // namespace flexframe
