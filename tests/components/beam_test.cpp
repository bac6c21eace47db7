// DynBeam: invariants against the thesis's appendices A and B, statics against the cantilever
// closed forms, eigenfrequencies against the continuum, and the thesis's first test at t = 1 s.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/core/errors.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

BeamSpec thesis_beam(int nelm = 5) {
  BeamSpec b;
  b.nelm = nelm;  // L = 1 m, 50 mm square, E = 70 GPa, G = 26 GPa, ρ = 2700 kg/m³
  return b;
}

TEST(BeamInvariants, ElementIntegralsMatchAppendixB) {
  const BeamSpec b = thesis_beam();
  const double L = b.L, A = b.section.A, rho = b.rho, n = b.nelm;
  for (int j = 1; j <= b.nelm; ++j) {
    const BeamElementInvariants e = beam_element_invariants(b, j);
    const double tol = 1e-12 * rho * A * L * L;
    // (55) S̄_j
    EXPECT_NEAR(e.Sbar(0, 0), rho * 0.5 * L * A / n, tol);
    EXPECT_NEAR(e.Sbar(1, 1), rho * 0.5 * L * A / n, tol);
    EXPECT_NEAR(e.Sbar(2, 4), -rho * L * L * A / (12 * n * n), tol);
    EXPECT_NEAR(e.Sbar(1, 5), rho * L * L * A / (12 * n * n), tol);
    EXPECT_NEAR(e.Sbar(2, 10), rho * L * L * A / (12 * n * n), tol);
    EXPECT_NEAR(e.Sbar(1, 11), -rho * L * L * A / (12 * n * n), tol);
    // (56)–(58) ŪS_11j, ŪS_12j, ŪS_13j
    EXPECT_NEAR(e.US[0](0), rho * L * L * A * (-2 + 3 * j) / (6 * n * n), tol);
    EXPECT_NEAR(e.US[0](6), rho * L * L * A * (-1 + 3 * j) / (6 * n * n), tol);
    EXPECT_NEAR(e.US[1](1), rho * L * L * A * (-7 + 10 * j) / (20 * n * n), tol);
    EXPECT_NEAR(e.US[1](5), rho * L * L * L * A * (-3 + 5 * j) / (60 * n * n * n), tol);
    EXPECT_NEAR(e.US[1](7), rho * L * L * A * (-3 + 10 * j) / (20 * n * n), tol);
    EXPECT_NEAR(e.US[1](11), -rho * L * L * L * A * (-2 + 5 * j) / (60 * n * n * n), tol);
    EXPECT_NEAR(e.US[2](4), -rho * L * L * L * A * (-3 + 5 * j) / (60 * n * n * n), tol);
    EXPECT_NEAR(e.US[2](10), rho * L * L * L * A * (-2 + 5 * j) / (60 * n * n * n), tol);
    // (59): ŪS_kl = 0 for k = 2, 3 in the thin beam
    for (int k = 3; k < 9; ++k) EXPECT_NEAR(e.US[k].cwiseAbs().maxCoeff(), 0.0, tol);
  }
  const FlexibleInvariants whole = beam_invariants(b);
  EXPECT_NEAR(whole.U(0), 0.5 * rho * L * L * A, 1e-12);         // (53)
  EXPECT_NEAR(whole.Ukl(0, 0), rho * L * L * L * A / 3, 1e-12);  // (54)
  EXPECT_NEAR(whole.Ukl(1, 1), 0.0, 1e-15);
}

TEST(BeamInvariants, MassMatrixIsAppendixAWithTheTorsionalInertia) {
  const BeamSpec b = thesis_beam();
  const double l = b.L / b.nelm, m = b.rho * b.section.A * l;
  const double Jx = b.rho * (b.section.I_y + b.section.I_z);
  // (52), with the J_x term, for one element
  Eigen::Matrix<double, 12, 12> M = Eigen::Matrix<double, 12, 12>::Zero();
  auto set = [&](int i, int j, double v) { M(i, j) = M(j, i) = v; };
  set(0, 0, 140), set(0, 6, 70), set(6, 6, 140);
  set(1, 1, 156), set(1, 5, 22 * l), set(1, 7, 54), set(1, 11, -13 * l);
  set(2, 2, 156), set(2, 4, -22 * l), set(2, 8, 54), set(2, 10, 13 * l);
  set(3, 3, 140 * Jx * l / m), set(3, 9, 70 * Jx * l / m), set(9, 9, 140 * Jx * l / m);
  set(4, 4, 4 * l * l), set(4, 8, -13 * l), set(4, 10, -3 * l * l);
  set(5, 5, 4 * l * l), set(5, 7, 13 * l), set(5, 11, -3 * l * l);
  set(7, 7, 156), set(7, 11, -22 * l), set(8, 8, 156), set(8, 10, 22 * l);
  set(10, 10, 4 * l * l), set(11, 11, 4 * l * l);
  M *= m / 420.0;
  const BeamElementInvariants e = beam_element_invariants(b, 2);
  EXPECT_LT((e.mff - M).cwiseAbs().maxCoeff(), 1e-12 * M.cwiseAbs().maxCoeff());
  // and the rigid inertia about the axis is the section's polar inertia J_x·L, coupled to the
  // torsion dofs as ∫J_x·N_θ (half an element's J_x·l at each interior node)
  const FlexibleInvariants whole = beam_invariants(b);
  EXPECT_NEAR(whole.Jr(0, 0), Jx * b.L, 1e-15);
  EXPECT_NEAR(whole.Gr(0, 3), Jx * l, 1e-15);                // node 2: two half elements
  EXPECT_NEAR(whole.Gr(0, whole.n - 3), Jx * l / 2, 1e-15);  // tip node: one half element
  EXPECT_NEAR(whole.Ukl(1, 1), 0.0, 1e-15);
}

/// Lowest generalised eigenvalues of (K, m_ff), as frequencies [rad/s].
Eigen::VectorXd clamped_frequencies(const BeamSpec& b) {
  const FlexibleInvariants inv = beam_invariants(b);
  const Eigen::MatrixXd K(inv.K), mff(inv.mff);  // small: nelm <= 40 here
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, mff);
  return es.eigenvalues().cwiseSqrt();
}

TEST(BeamModes, ClampedFrequenciesConvergeToTheContinuum) {
  const BeamSpec b = thesis_beam();
  const double EI = b.E * b.section.I_z, rhoA = b.rho * b.section.A, L = b.L;
  const double beta[3] = {1.87510407, 4.69409113, 7.85475744};  // cos βL·cosh βL = −1
  const double torsion =
      kPi / (2 * L) * std::sqrt(b.G * b.section.K_v / (b.rho * (b.section.I_y + b.section.I_z)));
  const double axial = kPi / (2 * L) * std::sqrt(b.E / b.rho);
  double previous = INFINITY;
  for (int nelm : {5, 10, 20, 40}) {
    BeamSpec bn = b;
    bn.nelm = nelm;
    const Eigen::VectorXd w = clamped_frequencies(bn);
    auto nearest = [&](double target) {
      double best = INFINITY;
      for (int i = 0; i < w.size(); ++i) best = std::min(best, std::abs(w(i) - target) / target);
      return best;
    };
    double worst = 0.0;
    for (double bl : beta)
      worst = std::max(worst, nearest(bl * bl / (L * L) * std::sqrt(EI / rhoA)));
    // linear torsion and axial elements converge as 1/nelm²: 1 % at nelm = 5
    EXPECT_LT(nearest(torsion), 2.0 / (nelm * nelm)) << nelm;
    EXPECT_LT(nearest(axial), 2.0 / (nelm * nelm)) << nelm;
    // Hermite bending elements converge as (β·l)⁴: the third mode's error is ~3/nelm⁴, and
    // halving the elements must divide it by about 16 (at least 12: order > 3.5)
    EXPECT_LT(worst, 4.0 / std::pow(nelm, 4)) << nelm;
    if (std::isfinite(previous)) {
      EXPECT_GT(previous / worst, 12.0) << nelm;
    }
    previous = worst;
  }
}

/// Tip deflection of the clamped beam under one world-fixed tip load: by the static solve, or
/// (dynamic) at t = 1 s of the damped motion started at rest.
Vec3d tip_statics(const Vec3d& force, const Vec3d& torque, Vec3d& rotation, bool dynamic = false) {
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  DynBeam::Params bp;
  bp.beam = thesis_beam();
  bp.damping = RayleighDamping::from_ratio(0.11771, 41.13, 712.8);  // the thesis models' setting
  auto& beam = m.add<DynBeam>("beam", bp);
  auto lf = [](const Vec3d& v) {
    return LoadFunctions{TimeFunction::constant(v(0)), TimeFunction::constant(v(1)),
                         TimeFunction::constant(v(2))};
  };
  auto& f = m.add<WorldForce>("f", WorldForce::Params{lf(force)});
  auto& t = m.add<WorldTorque>("t", WorldTorque::Params{lf(torque)});
  m.connect(clamp.frame_b, beam.frame_a);
  m.connect(beam.frame_b, f.frame_b);
  m.connect(beam.frame_b, t.frame_b);
  Dae dae = assemble(m);
  std::vector<double> y;
  if (dynamic) {
    SolverOptions o;
    o.t_end = 1.0;
    o.dt_out = 0.5;
    o.rtol = 1e-8;
    o.atol = 1e-12;
    y = test::simulate_into_memory(dae, o).y.back();
  } else {
    y = solve_static(dae).y;
  }
  Vec3d u;
  for (int i = 0; i < 3; ++i) {
    u(i) = y[dae.find("beam.u_b[" + std::to_string(i + 1) + "]")];
    rotation(i) = y[dae.find("beam.theta_b[" + std::to_string(i + 1) + "]")];
  }
  return u;
}

struct TipCase {
  Vec3d force, torque, u, theta;
};

std::vector<TipCase> tip_cases() {
  const BeamSpec b = thesis_beam();
  const double L = b.L, EA = b.E * b.section.A, EIy = b.E * b.section.I_y,
               EIz = b.E * b.section.I_z, GK = b.G * b.section.K_v, P = 1000.0;
  return {
      {Vec3d(P, 0, 0), Vec3d::Zero(), Vec3d(P * L / EA, 0, 0), Vec3d::Zero()},
      {Vec3d(0, P, 0), Vec3d::Zero(), Vec3d(0, P * L * L * L / (3 * EIz), 0),
       Vec3d(0, 0, P * L * L / (2 * EIz))},
      {Vec3d(0, 0, P), Vec3d::Zero(), Vec3d(0, 0, P * L * L * L / (3 * EIy)),
       Vec3d(0, -P * L * L / (2 * EIy), 0)},
      {Vec3d::Zero(), Vec3d(P, 0, 0), Vec3d::Zero(), Vec3d(P * L / GK, 0, 0)},
      {Vec3d::Zero(), Vec3d(0, P, 0), Vec3d(0, 0, -P * L * L / (2 * EIy)),
       Vec3d(0, P * L / EIy, 0)},
      {Vec3d::Zero(), Vec3d(0, 0, P), Vec3d(0, P * L * L / (2 * EIz), 0), Vec3d(0, 0, P * L / EIz)},
  };
}

TEST(BeamStatics, TipLoadsGiveTheCantileverClosedForms) {
  for (const TipCase& c : tip_cases()) {
    Vec3d theta;
    const Vec3d u = tip_statics(c.force, c.torque, theta);
    // Hermite elements are nodally exact for tip loads: agreement to rounding (1e-9 relative)
    const double scale = std::max(c.u.cwiseAbs().maxCoeff(), c.theta.cwiseAbs().maxCoeff());
    EXPECT_LT((u - c.u).cwiseAbs().maxCoeff(), 1e-9 * scale)
        << c.force.transpose() << " | " << c.torque.transpose();
    EXPECT_LT((theta - c.theta).cwiseAbs().maxCoeff(), 1e-9 * scale);
  }
}

TEST(BeamStatics, DampedMotionSettlesOnTheClosedFormsByOneSecond) {
  for (const TipCase& c : tip_cases()) {
    Vec3d theta;
    const Vec3d u = tip_statics(c.force, c.torque, theta, /*dynamic=*/true);
    // ζ ≈ 0.12 on the first mode: the transient has decayed to ~1e-13 by t = 1 s; the solver's
    // tolerance (rtol 1e-8) sets the agreement
    const double scale = std::max(c.u.cwiseAbs().maxCoeff(), c.theta.cwiseAbs().maxCoeff());
    EXPECT_LT((u - c.u).cwiseAbs().maxCoeff(), 1e-5 * scale)
        << c.force.transpose() << " | " << c.torque.transpose();
    EXPECT_LT((theta - c.theta).cwiseAbs().maxCoeff(), 1e-5 * scale);
  }
}

TEST(CrossSections, TableTwoAndThree) {
  const double pi = 3.14159265358979323846;
  const CrossSection c = CrossSection::circle(0.1);
  EXPECT_NEAR(c.A, pi * 0.01 / 4, 1e-15);
  EXPECT_NEAR(c.K_v, 2 * c.I_y, 1e-18);                       // polar = I_y + I_z for a circle
  const CrossSection r = CrossSection::rectangle(0.1, 0.05);  // a/b = 2: F = 0.686
  EXPECT_NEAR(r.K_v, 0.1 * std::pow(0.05, 3) / 3 * 0.686, 1e-15);
  EXPECT_NEAR(r.I_z, 0.05 * std::pow(0.1, 3) / 12, 1e-18);
  EXPECT_NEAR(st_venant_factor(1.75), 0.5 * (0.587 + 0.686), 1e-12);  // interpolated
  EXPECT_NEAR(st_venant_factor(1e9), 1.0, 1e-6);
  const CrossSection t = CrossSection::tube(0.1, 0.01);  // d_i = d_o − t (thesis (49))
  EXPECT_NEAR(t.A, pi * (0.01 - 0.0081) / 4, 1e-15);
  EXPECT_THROW(CrossSection::tube(0.1, 0.2), ParameterError);
  EXPECT_THROW(CrossSection::rectangle(-1, 0.1), ParameterError);
}

TEST(RayleighDamping, RatioHoldsAtBothFrequencies) {
  const RayleighDamping d = RayleighDamping::from_ratio(0.05, 10.0, 200.0);
  for (double f : {10.0, 200.0}) {
    const double w = 2 * 3.14159265358979323846 * f;
    EXPECT_NEAR(d.alpha1 / (2 * w) + d.alpha2 * w / 2, 0.05, 1e-15);  // thesis (50)
  }
  EXPECT_THROW(RayleighDamping::from_ratio(0.05, 200.0, 10.0), ParameterError);
}

TEST(BeamDynamics, ForceXZTorqueXZSettlesOnTheLinearStaticSolution) {
  auto a = test::assemble_named("ForceXZTorqueXZ");
  SolverOptions o = find_model("ForceXZTorqueXZ").defaults;
  o.dt_out = 0.1;
  const auto tr = test::simulate_into_memory(a.dae, o);
  const std::size_t k = tr.t.size() - 1;
  const double closed[6] = {5.714286e-6, 1.371429e-2,  9.142857e-3,
                            4.374772e-2, -1.371429e-2, 2.742857e-2};
  const char* names[6] = {"beam.u_b[1]",     "beam.u_b[2]",     "beam.u_b[3]",
                          "beam.theta_b[1]", "beam.theta_b[2]", "beam.theta_b[3]"};
  // the closed forms are given to 7 digits; the damped transient has decayed below 1e-6 by 1 s
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(tr(names[i], k) / closed[i], 1.0, 1e-5) << names[i];
}

}  // namespace
}  // namespace flexframe

namespace flexframe {
namespace {

class BeamJacobian : public ::testing::TestWithParam<std::pair<const char*, test::Params>> {};

TEST_P(BeamJacobian, MatchesRowScaledCentralDifferencesWithTheRealMaterial) {
  // the aluminium beam itself, not a softened one: its elastic rows carry E·A/l ~ 1e9 beside
  // kinematic rows of order 1, so each row is compared on its own scale
  auto a = test::assemble_named(GetParam().first, GetParam().second);
  // deformations of a few cm/rad (the differential unknowns), the rest spread by 0.3
  const auto [y, yp] = test::perturbed_state(a.dae, 7, 0.3, 0.02);
  // central differences with h = 1e-6·(1 + |y|): truncation ~1e-12 and rounding ~1e-10 of a
  // row's largest entry (eps·|terms|/h with terms ~1e8·|J|·h); 1e-7 leaves margin, and a
  // missing or wrong term is of order 1e-3 or more (measured: at most 3.6e-10)
  for (double cj : {0.0, 1.0, 1e4})
    EXPECT_LT(test::row_scaled_jacobian_mismatch(a.dae, 0.013, cj, y, yp), 1e-7) << "cj = " << cj;
}

INSTANTIATE_TEST_SUITE_P(
    Models, BeamJacobian,
    ::testing::Values(std::pair<const char*, test::Params>{"ForceXZTorqueXZ", {}},
                      std::pair<const char*, test::Params>{"ForceXZTorqueXZFlipped", {}},
                      std::pair<const char*, test::Params>{"FreeBeam", {}},
                      std::pair<const char*, test::Params>{"TwoBeamsAndBody", {}},
                      // prescribed motion of frame_a, assigned through the prismatic
                      std::pair<const char*, test::Params>{"TranslationY", {}},
                      std::pair<const char*, test::Params>{"TranslationYFlipped", {}},
                      // dense modal matrices: every elastic row reads every coordinate
                      std::pair<const char*, test::Params>{"ForceXZTorqueXZ", {{"modes", 4.0}}},
                      std::pair<const char*, test::Params>{"SpinUpBeam", {{"nelm", 2.0}}},
                      std::pair<const char*, test::Params>{"EndMomentBeam", {{"segments", 2.0}}},
                      // long enough that a dense row's chain rule is what a colouring would miss
                      std::pair<const char*, test::Params>{"ForceXZTorqueXZ", {{"nelm", 20.0}}},
                      std::pair<const char*, test::Params>{"BeamChain",
                                                           {{"k", 2.0}, {"segments", 2.0}}},
                      // the massless form: the flow rates, the Taylor-mode rate equations
                      std::pair<const char*, test::Params>{"StiffBeamTipLoad", {{"turn", 0.8}}},
                      std::pair<const char*, test::Params>{"StiffBeamTipLoad",
                                                           {{"reversed", 1.0}, {"turn", 0.8}}},
                      std::pair<const char*, test::Params>{"StiffBeamTipLoad", {{"alpha2", 0.02}}}),
    [](const auto& info) {
      return std::string(info.param.first) + "_" + std::to_string(info.index);
    });

TEST(BeamJacobianCost, ADPassesDoNotGrowWithTheElements) {
  // the balance and energy rows read every coordinate; given by their own chain rule
  // (FlexibleBody::dense_jacobian), they leave the colouring the banded rest: as many AD passes
  // at 160 elements as at 5 (with them in the colouring every coordinate and rate needs its own
  // colour: 2·966/16 ≈ 121 passes at nelm 160)
  const int at5 = test::assemble_named("ForceXZTorqueXZ").dae.structure().jacobian_passes;
  const auto a160 = test::assemble_named("ForceXZTorqueXZ", {{"nelm", 160.0}});
  EXPECT_EQ(a160.dae.structure().jacobian_passes, at5);
  EXPECT_EQ(a160.dae.structure().dense_rows, 9);  // balance.f, balance.t, energy
  EXPECT_LE(at5, 12);
}

}  // namespace
}  // namespace flexframe
