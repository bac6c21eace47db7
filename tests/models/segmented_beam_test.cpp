// tests/models/segmented_beam_test.cpp — DynBeam with segments = n: the end-moment quarter circle
// and its 1/n² convergence, the equality with a chain of separate beams, the DAE of one segment,
// and the exact Jacobian of the internal joints.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// frame_b of EndMomentBeam at its static equilibrium: tip position and rotation about z.
struct Tip {
  double x, y, phi;
  /// Distance from the quarter circle's tip (2L/π, 2L/π), L = 1 m.
  double error() const { return std::hypot(x - 2 / kPi, y - 2 / kPi); }
};

Tip end_moment_tip(int segments) {
  auto a = test::assemble_named("EndMomentBeam", {{"segments", segments}});
  const StaticResult r = solve_static(a.dae);
  auto y = [&](const std::string& name) { return r.y[a.dae.find(name)]; };
  // T (world -> frame_b) of a rotation φ about z: T_11 = cos φ, T_12 = sin φ
  return {y("beam.frame_b.r_0[1]"), y("beam.frame_b.r_0[2]"),
          std::atan2(y("beam.frame_b.R.T[1,2]"), y("beam.frame_b.R.T[1,1]"))};
}

/// The tip of n straight linear segments under an end moment: each bends through θ = π/(2n)
/// with its tip at (l, l·θ/2) in its own frame (the linear cantilever: no shortening, v =
/// M·l²/2EI), and the next segment starts turned by θ.
Tip linear_chain_tip(int n) {
  const double l = 1.0 / n, th = kPi / (2 * n);
  Tip t{0, 0, 0};
  for (int j = 0; j < n; ++j) {
    t.x += std::cos(t.phi) * l - std::sin(t.phi) * l * th / 2;
    t.y += std::sin(t.phi) * l + std::cos(t.phi) * l * th / 2;
    t.phi += th;
  }
  return t;
}

TEST(EndMomentBeam, SixteenSegmentsBendIntoAQuarterCircle) {
  const Tip t = end_moment_tip(16);
  // each linear segment keeps its chord length, the arc's is l·(1 − θ²/6): at θ = π/32 the tip
  // is off by about L·θ²/6 = 1.6e-3·L (1.45e-3·L, the errors turning along the arc)
  EXPECT_LT(t.error(), 2e-3) << "tip (" << t.x << ", " << t.y << ")";
  // the end moment is the same about z in every segment's frame and a linear beam under an end
  // moment rotates by exactly M·l/(E·I): the rotations add up to π/2 to the solve's tolerance
  EXPECT_NEAR(t.phi, kPi / 2, 1e-6);
}

TEST(EndMomentBeam, TipIsTheChainOfLinearSegments) {
  // the whole error is the linear segments' own: the joints between them add none
  for (int n : {1, 3, 8}) {
    const Tip t = end_moment_tip(n), p = linear_chain_tip(n);
    // the static residual tolerance (1e-10 relative) leaves the positions good to ~1e-9 m
    EXPECT_NEAR(t.x, p.x, 1e-8) << n << " segments";
    EXPECT_NEAR(t.y, p.y, 1e-8) << n << " segments";
    EXPECT_NEAR(t.phi, kPi / 2, 1e-8) << n << " segments";
  }
}

TEST(EndMomentBeam, TipErrorFallsLikeOneOverSegmentsSquared) {
  const double e4 = end_moment_tip(4).error(), e8 = end_moment_tip(8).error();
  // e(n) = L·θ²/6·c·(1 + O(θ²)) with θ = π/(2n): the ratio is 4 up to the O(θ²) terms, which
  // the linear-chain closed form puts at 4.011 for n = 4 → 8; 4 ± 0.05 fails for 1/n or 1/n³
  EXPECT_NEAR(e4 / e8, 4.0, 0.05) << "e4 = " << e4 << ", e8 = " << e8;
  EXPECT_GT(e4, 1e-2);  // and the error is the linear beam's, not rounding
}

/// The tip of a trajectory: frame_b's world position at every output.
std::vector<std::vector<double>> tip_history(const test::Trajectory& tr, const std::string& beam) {
  std::vector<std::vector<double>> h;
  for (int k = 1; k <= 3; ++k)
    h.push_back(tr.series(beam + ".frame_b.r_0[" + std::to_string(k) + "]"));
  return h;
}

TEST(SegmentedBeam, EqualsAChainOfSeparateBeams) {
  // the same equations: segment j's frame_b is the joint that a connect would make a node
  const SolverOptions o = test::tight(0.02, 1e-3);
  // (the same damping and torque port in both: the thesis model's defaults differ)
  auto seg = test::assemble_named("ForceXZTorqueXZ",
                                  {{"segments", 3}, {"material_damping", 1}, {"exact_port", 1}});
  auto chain = test::assemble_named("BeamChain", {{"k", 3}});
  const auto a = tip_history(test::simulate_into_memory(seg.dae, o), "beam");
  const auto b = tip_history(test::simulate_into_memory(chain.dae, o), "beam3");
  ASSERT_EQ(a[0].size(), b[0].size());
  double deflection = 0.0, diff = 0.0;
  for (int k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < a[k].size(); ++i) {
      const double rest = k == 0 ? 1.0 : 0.0;  // frame_b's undeformed position (L, 0, 0)
      deflection = std::max(deflection, std::abs(b[k][i] - rest));
      diff = std::max(diff, std::abs(a[k][i] - b[k][i]));
    }
  // damped, 20 outputs of a 41 Hz vibration at rtol 1e-10: only the order of the unknowns and
  // so the rounding differ; once the step sequences part, the two runs differ by up to their
  // global errors, a few tens of rtol (measured 1.3e-9 of the deflection with the nominal-size
  // Newton weights, 4e-11 with none), and a different equation shows at 1e-4 or more
  EXPECT_GT(deflection, 1e-3);
  EXPECT_LT(diff, 1e-8 * deflection) << "deflection " << deflection;
}

TEST(SegmentedBeam, OneSegmentKeepsTheSingleBeamsNamesAndOrder) {
  // the variables and equations of the beam before segments existed: no prefix, no joints
  auto a = test::assemble_named("ForceXZTorqueXZ");
  const int n = 6 * 5;
  std::vector<std::string> vars, eqs;
  for (const std::string& v : a.dae.variable_names())
    if (v.rfind("beam.", 0) == 0 && v.rfind("beam.frame_", 0) != 0) vars.push_back(v);
  for (const std::string& e : a.dae.equation_names())
    if (e.rfind("beam.", 0) == 0) eqs.push_back(e);
  std::vector<std::string> want_vars, want_eqs;
  auto add = [](std::vector<std::string>& to, const std::string& name, int count) {
    for (int i = 1; i <= count; ++i) to.push_back("beam." + name + "[" + std::to_string(i) + "]");
  };
  add(want_vars, "q", n);
  add(want_vars, "qd", n);
  add(want_vars, "u_b", 3);
  add(want_vars, "theta_b", 3);
  for (const char* energy : {"beam.E_kin", "beam.E_el", "beam.E_pot"}) want_vars.push_back(energy);
  for (const char* block :
       {"kin.r_0", "kin.R.T", "kin.v_0", "kin.w", "kin.a_0", "kin.z", "balance.f", "balance.t"})
    add(want_eqs, block, std::string(block) == "kin.R.T" ? 9 : 3);
  add(want_eqs, "der_q", n);
  add(want_eqs, "elastic", n);
  add(want_eqs, "out_u_b", 3);
  add(want_eqs, "out_theta_b", 3);
  add(want_eqs, "energy", 3);
  EXPECT_EQ(vars, want_vars);
  EXPECT_EQ(eqs, want_eqs);
}

TEST(SegmentedBeam, DeclaresTheEquationsOfAChain) {
  auto a = test::assemble_named("EndMomentBeam", {{"segments", 3}, {"nelm", 2}});
  const Component& beam = *a.model->find("beam");
  const int n = 3, N = 12;
  // per segment 2N + 36, plus the whole beam's 6 outputs; per segment 2N + 6 unknowns, 30 per
  // joint, 6 outputs: 30 fewer, frame_b's 24 potentials and frame_a's 6 flows; 3 energies
  EXPECT_EQ(beam.n_equations(), n * (2 * N + 36) + 6 + 3);
  EXPECT_EQ(beam.n_internal(), n * (2 * N + 6) + 30 * (n - 1) + 6 + 3);
  EXPECT_GE(a.dae.try_find("beam.segment[3].q[12]"), 0);
  EXPECT_GE(a.dae.try_find("beam.joint[2].R.T[3,3]"), 0);
  EXPECT_GE(a.dae.try_find("beam.joint[2].t[3]"), 0);
  EXPECT_LT(a.dae.try_find("beam.joint[3].r_0[1]"), 0);  // the last joint is frame_b
}

TEST(SegmentedBeam, WholeBeamOutputsAreFrameBRelativeToFrameA) {
  auto a = test::assemble_named("EndMomentBeam", {{"segments", 4}, {"scale", 0.5}});
  const StaticResult r = solve_static(a.dae);
  auto y = [&](const std::string& name) { return r.y[a.dae.find(name)]; };
  // frame_a is clamped at the origin, unrotated: u_b = r_0,b − (L, 0, 0), theta_b[3] = φ_b
  EXPECT_NEAR(y("beam.u_b[1]"), y("beam.frame_b.r_0[1]") - 1.0, 1e-12);
  EXPECT_NEAR(y("beam.u_b[2]"), y("beam.frame_b.r_0[2]"), 1e-12);
  EXPECT_NEAR(y("beam.theta_b[3]"), kPi / 4, 1e-8);  // half the quarter-circle moment
  double sum = 0.0;                                  // planar: the segments' rotations add up
  for (int j = 1; j <= 4; ++j) sum += y("beam.segment[" + std::to_string(j) + "].theta_b[3]");
  EXPECT_NEAR(sum, kPi / 4, 1e-8);
}

class SegmentedJacobian : public ::testing::TestWithParam<const char*> {};

TEST_P(SegmentedJacobian, MatchesCentralDifferences) {
  // a soft beam (E = G = 1 kPa, rho = 1): with the aluminium's K ~ 1e9 the rounding of the
  // residual swamps central differences (1e-2 already at segments = 1)
  auto a = test::assemble_named(
      GetParam(), {{"segments", 3}, {"nelm", 2}, {"E", 1e3}, {"G", 1e3}, {"rho", 1.0}});
  const auto [y, yp] = test::perturbed_state(a.dae, 5, 0.1);
  // as tests/core/jacobian_test.cpp: central differences are good to ~1e-9 here
  for (double cj : {0.0, 1.0, 250.0})
    EXPECT_LT(test::jacobian_mismatch(a.dae, 0.013, cj, y, yp), 1e-7) << "cj = " << cj;
}

// clamped (joints driven from frame_a) and free (the beam a root with rigid states)
INSTANTIATE_TEST_SUITE_P(Models, SegmentedJacobian, ::testing::Values("EndMomentBeam", "FreeBeam"));

}  // namespace
}  // namespace flexframe
