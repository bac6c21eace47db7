// Closed kinematic loops: the assembler's loop cuts and dummy derivatives
// (core/loop_closure.cpp), on the models of models/loops.cpp, checked against closed forms
// (the clamped–clamped beam's deflection and frequency), conservation (the undamped four-bar's
// energy), the constraints themselves, and the same mechanism built the other way round.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/loop_cut.hpp"
#include "flexframe/solver/linear_modes.hpp"
#include "models/registry.hpp"
#include "tests/support.hpp"

namespace flexframe::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kPi = 3.14159265358979323846;

/// The message of the ModelError assembling `m` throws ("" and a failure if it assembles).
std::string assembly_error(Model& m) {
  try {
    assemble(m);
  } catch (const ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << "assembled";
  return "";
}

TEST(Loops, JacobianWithDummyDerivativesIsExact) {
  // a dummy derivative is an unknown of its own (no cj), also in a beam's dense rows: the AD
  // Jacobian must equal the central difference at a perturbed state, at two values of cj
  for (const char* name : {"RigidFourBar", "ClampedClampedBeam", "FlexibleSliderCrank"}) {
    const Assembled a = assemble_named(name);
    const PerturbedState s = perturbed_state(a.dae, 3, 1e-2, 1e-4);
    for (double cj : {0.0, 37.0})
      EXPECT_LT(row_scaled_jacobian_mismatch(a.dae, 0.1, cj, s.y, s.yp), 1e-6)
          << name << ", cj " << cj;
  }
}

TEST(Loops, StructureReportShowsTheCutTheConstraintsAndTheDependentCoordinates) {
  const Assembled a = assemble_named("RigidFourBar");
  const std::string text = a.dae.structure().to_text();
  // the planar loop's three out-of-plane constraints are implied by the others
  EXPECT_THAT(text, AllOf(HasSubstr("cut at rev4.frame_b"), HasSubstr("r[1], r[2], phi[3]"),
                          HasSubstr("redundant"), HasSubstr("r[3], phi[1], phi[2]"),
                          HasSubstr("der(rev4.phi)"), HasSubstr("structural index: 1")));
  // one degree of freedom: two states (an angle and its rate) are left
  EXPECT_EQ(a.dae.structure().states.size(), 2u);
}

double mid_span_closed_form(double P, double L, double E, double a) {
  const double I = a * a * a * a / 12.0;  // the 50 mm square section
  return P * L * L * L / (192.0 * E * I);
}

TEST(Loops, ClampedClampedStaticDeflectionIsTheClosedForm) {
  // mid-span is a node of cubic elements, where their static solution is exact: P·L³/(192·E·I)
  // to rounding, both ways round; 1e-9 leaves the Newton tolerance room
  const double w = mid_span_closed_form(1000.0, 1.0, 70e9, 0.05);
  for (const char* name : {"ClampedClampedBeam", "ClampedClampedBeamReversed"}) {
    const Assembled a = assemble_named(name);
    const StaticResult s = solve_static(a.dae);
    const std::string mid =
        std::string(name) == "ClampedClampedBeam" ? "half1.frame_b.r_0[2]" : "half2.frame_b.r_0[2]";
    EXPECT_NEAR(s.y[a.dae.find(mid)], -w, 1e-9 * w) << name;
    // the cut frame (half2.frame_b: at the right clamp forward, at mid-span reversed) is
    // where the tree puts its node, to the static solver's tolerance (1e-10 backward error
    // on rows of size 1 m)
    const bool forward = std::string(name) == "ClampedClampedBeam";
    const std::string node = forward ? "right.frame_b" : "half1.frame_a";
    for (int k = 1; k <= 3; ++k) {
      const std::string r = ".r_0[" + std::to_string(k) + "]";
      EXPECT_NEAR(s.y[a.dae.find("half2.frame_b" + r)], s.y[a.dae.find(node + r)], 1e-10)
          << name << r;
    }
  }
}

TEST(Loops, ClampedClampedFirstFrequencyIsTheContinuums) {
  // β₁L = 4.7300 (cos βL·cosh βL = 1): f1 = (β₁L)²/(2π·L²)·√(E·I/(ρ·A)); at nelm = 20 cubic
  // elements are within 1e-5 of it, so 0.1 % tests the loop's constraints, not the mesh
  const Assembled a = assemble_named("ClampedClampedBeam", {{"nelm", 20}, {"zeta", 0}, {"P", 0}});
  const StaticResult s = solve_static(a.dae);
  std::vector<double> y(a.dae.size());
  a.dae.restrict(s.y.data(), y.data());
  const std::vector<LinearMode> modes = linear_modes(a.dae, 0.0, y);
  ASSERT_FALSE(modes.empty());
  const double beta = 4.730040744862704, h = 0.05;
  const double f1 = beta * beta / (2 * kPi) * std::sqrt(70e9 * h * h * h * h / 12 / (2700 * h * h));
  // the square section has two first modes, in y and in z
  EXPECT_NEAR(modes[0].frequency, f1, 1e-3 * f1);
  EXPECT_NEAR(modes[1].frequency, f1, 1e-3 * f1);
  EXPECT_LT(std::abs(modes[0].damping), 1e-9);
  // no rigid mode is left: the loop's constraints hold the tip
  EXPECT_GT(modes[0].frequency, 0.9 * f1);
}

/// The lowest modes of a registered model linearised about its static equilibrium.
std::vector<LinearMode> modes_of(const std::string& name, const Params& sets) {
  const Assembled a = assemble_named(name, sets);
  const StaticResult s = solve_static(a.dae);
  std::vector<double> y(a.dae.size());
  a.dae.restrict(s.y.data(), y.data());
  return linear_modes(a.dae, 0.0, y);
}

TEST(LinearModes, PendulumAndPinnedRodHaveTheirClosedForms) {
  // a point mass on a 1 m rod: √(g/L)/(2π), one mode; the slider crank at rest: its rod is
  // pinned at both ends in its plane, π/(2·L²)·√(E·I/(ρ·A)) (8 cubic elements: 2e-5 off), and
  // clamped out of it (the revolutes' axes are z), (4.7300/π)² times that
  const std::vector<LinearMode> p = modes_of("Pendulum", {});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].frequency, std::sqrt(9.81) / (2 * kPi), 1e-9);
  const std::vector<LinearMode> r = modes_of("FlexibleSliderCrank", {{"omega", 0}, {"zeta", 0}});
  const double d = 6e-3, I = kPi * d * d * d * d / 64, A = kPi * d * d / 4;
  const double f_pinned = kPi / (2 * 0.09) * std::sqrt(200e9 * I / (7870 * A));
  ASSERT_GE(r.size(), 2u);
  EXPECT_NEAR(r[0].frequency, f_pinned, 1e-3 * f_pinned);
  const double beta = 4.730040744862704 / kPi;
  EXPECT_NEAR(r[1].frequency, beta * beta * f_pinned, 1e-3 * beta * beta * f_pinned);
}

TEST(Loops, ReversedClampedClampedBeamMovesAsTheForwardOne) {
  // both halves turned round: the cut is at mid-span instead of at the right clamp, and
  // strain-rate damping does not depend on the end; the mid-span history agrees to far below
  // the integration error (rtol 1e-11)
  SolverOptions o = tight(0.05, 1e-4);
  o.rtol = 1e-11;
  o.atol = 1e-14;
  const Assembled f = assemble_named("ClampedClampedBeam");
  const Assembled r = assemble_named("ClampedClampedBeamReversed");
  const Trajectory tf = simulate_into_memory(f.dae, o);
  const Trajectory tr = simulate_into_memory(r.dae, o);
  const auto a = tf.series("half1.frame_b.r_0[2]"), b = tr.series("half2.frame_b.r_0[2]");
  ASSERT_EQ(a.size(), b.size());
  double peak = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    peak = std::max(peak, std::abs(a[k]));
    diff = std::max(diff, std::abs(a[k] - b[k]));
  }
  EXPECT_GT(peak, 1e-4);  // it did move: the step load overshoots the 0.143 mm static value
  EXPECT_LT(diff, 1e-9 * peak);
}

TEST(Loops, BeamDrivenAlikeAtBothEndsTranslatesRigidly) {
  // thesis table 1, first row: frame_a and frame_b both prescribed. The same uniform motion at
  // both is a rigid translation: no deformation (1e-9 m against the 0.63 m travelled)
  SolverOptions o = tight(0.1, 1e-3);
  o.rtol = 1e-9;
  o.atol = 1e-12;
  const Assembled same = assemble_named("BeamPrescribedBothEnds", {{"uniform", 1}});
  const Trajectory t = simulate_into_memory(same.dae, o);
  double q_max = 0.0;
  for (std::size_t k = 0; k < t.t.size(); ++k)
    for (int i = 1; i <= 30; ++i)
      q_max = std::max(q_max, std::abs(t("beam.q[" + std::to_string(i) + "]", k)));
  EXPECT_LT(q_max, 1e-9);
  EXPECT_NEAR(t("beam.frame_b.r_0[2]", t.t.size() - 1), 2 * kPi * 10 * 0.1 * 0.1, 1e-12);
  // The same sine bends it by its inertia, ρ·A·ÿ between two clamps (10 Hz is far below
  // their f1 = 262 Hz: quasi-static).
  // Cubic elements carry a uniform load exactly at their nodes: at x = 0.4 (the second interior
  // node, q[8] its u_y in frame_a) w = q·x²·(L − x)²/(24·E·I), q = −ρ·A·ÿ. At the sine's first peak
  // (25 ms) the start's free vibration (relative size ω/ω1 = 0.04) has decayed by e^(−ζ·ω1·t) =
  // e^(−4.8), and the dynamic amplification is (ω/ω1)² = 0.15 %: 2 % holds both
  const Assembled sine = assemble_named("BeamPrescribedBothEnds");
  const Trajectory s = simulate_into_memory(sine.dae, o);
  const double w = 2 * kPi * 10, x = 0.4, h = 0.05;
  const double sag = 2700 * h * h * (0.1 * w * w) * x * x * (1 - x) * (1 - x) /
                     (24 * 70e9 * h * h * h * h / 12);  // ÿ = −0.1·ω² at the peak
  EXPECT_NEAR(s("beam.q[8]", 25), sag, 0.02 * sag);
  // frame_b held still (A_b = 0): its displacement relative to frame_a is the drive's
  const Assembled other = assemble_named("BeamPrescribedBothEnds", {{"A_b", 0.0}});
  const Trajectory u = simulate_into_memory(other.dae, o);
  for (std::size_t k = 0; k < u.t.size(); ++k) {
    ASSERT_NEAR(u("beam.frame_b.r_0[2]", k), 0.0, 1e-12);
    ASSERT_NEAR(u("beam.u_b[2]", k), -u("drive_a.s", k), 1e-12);
  }
}

/// Largest |closure| of position and of velocity between the cut frame and its tree node.
std::pair<double, double> closure_residuals(const Trajectory& t, const std::string& cut,
                                            const std::string& node) {
  double p = 0.0, v = 0.0;
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const FrameState a = frame_state(t, cut, k), b = frame_state(t, node, k);
    p = std::max({p, (a.r - b.r).cwiseAbs().maxCoeff(), (a.T - b.T).cwiseAbs().maxCoeff()});
    v = std::max({v, (a.v - b.v).cwiseAbs().maxCoeff(), (a.w - b.w).cwiseAbs().maxCoeff()});
  }
  return {p, v};
}

double four_bar_energy(const Trajectory& t, std::size_t k) {
  double e = 0.0;
  for (const char* link : {"link1", "link2", "link3"})
    e += t(std::string(link) + ".E_kin", k) + t(std::string(link) + ".E_pot", k);
  return e;
}

TEST(Loops, UndampedFourBarKeepsItsEnergyAndItsConstraints) {
  // 10 s, rtol 1e-10: energy within 1e-6 of the largest kinetic energy, the constraints of the
  // loop at position and velocity level within atol (they are equations of the DAE: no drift)
  SolverOptions o = tight(10.0, 1e-2);
  const Assembled a = assemble_named("RigidFourBar");
  const Trajectory t = simulate_into_memory(a.dae, o);
  ASSERT_EQ(t.t.back(), 10.0);
  double e_kin = 0.0, drift = 0.0;
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    e_kin = std::max(e_kin, t("link1.E_kin", k) + t("link2.E_kin", k) + t("link3.E_kin", k));
    drift = std::max(drift, std::abs(four_bar_energy(t, k) - four_bar_energy(t, 0)));
  }
  EXPECT_GT(e_kin, 0.5);  // it swings: about 1.1 J at the bottom
  EXPECT_LT(drift, 1e-6 * e_kin);
  const auto [p, v] = closure_residuals(t, "rev4.frame_b", "ground.frame_b");
  EXPECT_LT(p, o.atol);
  EXPECT_LT(v, o.atol);
}

TEST(Loops, ReversedFourBarMovesAsTheForwardOne) {
  // every joint and link turned round: the tree runs the other way round the loop and the
  // cut is at the rocker's other end; at rtol 1e-12 the links' positions agree to 1e-9 m
  SolverOptions o = tight(2.0, 1e-2);
  o.rtol = 1e-12;
  o.atol = 1e-14;
  const Assembled f = assemble_named("RigidFourBar");
  const Assembled r = assemble_named("RigidFourBarReversed");
  const Trajectory tf = simulate_into_memory(f.dae, o);
  const Trajectory tr = simulate_into_memory(r.dae, o);
  ASSERT_EQ(tf.t.size(), tr.t.size());
  double diff = 0.0;
  for (std::size_t k = 0; k < tf.t.size(); ++k) {
    // the coupler's ends: B is link1.frame_b forward, link1.frame_a reversed; C likewise
    diff = std::max(
        diff,
        (frame_state(tf, "link1.frame_b", k).r - frame_state(tr, "link1.frame_a", k).r).norm());
    diff = std::max(
        diff,
        (frame_state(tf, "link2.frame_b", k).r - frame_state(tr, "link2.frame_a", k).r).norm());
  }
  EXPECT_LT(diff, 1e-9);
}

TEST(Loops, GeneralizedAlphaHandlesTheLoopConstraints) {
  // the same index-1 system: genalpha at ρ∞ = 1 (energy kept, second order) follows IDA's
  // four-bar to O(dt²) and keeps the constraints to its Newton tolerance
  SolverOptions o = tight(2.0, 1e-2);
  const Assembled a = assemble_named("RigidFourBar");
  const Trajectory ida = simulate_into_memory(a.dae, o);
  SolverOptions g = o;
  g.method = Method::genalpha;
  g.dt = 1e-3;
  g.rho_inf = 1.0;
  const Trajectory ga = simulate_into_memory(a.dae, g);
  ASSERT_EQ(ida.t.size(), ga.t.size());
  double diff = 0.0;
  for (std::size_t k = 0; k < ida.t.size(); ++k)
    diff = std::max(
        diff,
        (frame_state(ida, "link2.frame_b", k).r - frame_state(ga, "link2.frame_b", k).r).norm());
  EXPECT_LT(diff, 1e-3);  // (ω·dt)² ≈ 2e-5 per radian of swing, over a few periods
  const auto [p, v] = closure_residuals(ga, "rev4.frame_b", "ground.frame_b");
  EXPECT_LT(p, 1e-10);
  EXPECT_LT(v, 1e-9);
}

TEST(Loops, FlexibleSliderCrankKeepsItsConstraints) {
  // the classic flexible mechanism: the rod bends by millimetres while the loop stays closed to
  // atol at position and velocity level, with IDA and with generalized-α
  const Assembled a = assemble_named("FlexibleSliderCrank", {{"nelm", 2}});
  SolverOptions o;
  o.t_end = 0.1;
  o.dt_out = 1e-4;
  o.rtol = 1e-6;
  o.atol = 1e-9;
  const Trajectory t = simulate_into_memory(a.dae, o);
  const auto [p, v] = closure_residuals(t, "slide.frame_b", "pin.frame_b");
  EXPECT_LT(p, o.atol);
  EXPECT_LT(v, o.atol);
  double bend = 0.0;  // rod1.frame_b (mid-span) off the chord from the crank pin to the slider
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const Vec3d a0 = frame_state(t, "rod1.frame_a", k).r, b0 = frame_state(t, "rod2.frame_b", k).r;
    const Vec3d m0 = frame_state(t, "rod1.frame_b", k).r;
    bend = std::max(bend, (b0 - a0).normalized().cross(m0 - a0).norm());
  }
  EXPECT_GT(bend, 1e-4);
  EXPECT_LT(bend, 2e-2);
  SolverOptions g = o;
  g.method = Method::genalpha;
  g.dt = 1e-4;
  const Trajectory ga = simulate_into_memory(a.dae, g);
  const auto [pg, vg] = closure_residuals(ga, "slide.frame_b", "pin.frame_b");
  EXPECT_LT(pg, o.atol);
  EXPECT_LT(vg, o.atol);
}

TEST(Loops, ALoopThatCannotCloseIsRefusedWithTheMismatch) {
  // world → rev1 → a 1 m rod → rev2 back to world's frame: rev2's two frames are 1 m apart
  // whatever the angles, and the message says which constraint and by how much
  Model m;
  auto& world = m.add<World>("world");
  auto& rev1 = m.add<Revolute>("rev1");
  auto& rod = m.add<FixedTranslation>("rod");
  auto& rev2 = m.add<Revolute>("rev2");
  m.connect(world.frame_b, rev1.frame_a);
  m.connect(rev1.frame_b, rod.frame_a);
  m.connect(rod.frame_b, rev2.frame_a);
  m.connect(rev2.frame_b, world.frame_b);
  EXPECT_THAT(assembly_error(m),
              AllOf(HasSubstr("cannot close"), HasSubstr("rev2"), HasSubstr("rod"),
                    HasSubstr("r[1]"), HasSubstr("off by 1 m")));
}

TEST(Loops, TwoGroundsThatAgreeAreARedundantSupport) {
  // a rigid rod between two clamps that agree: all six constraints hold by the geometry, so
  // all are redundant and their cut flows zero; a clamp 0.25 m off cannot close
  for (double x : {1.0, 1.25}) {
    Model m;
    auto& world = m.add<World>("world");
    auto& rod = m.add<FixedTranslation>("rod");
    auto& wall = m.add<Fixed>("wall", Fixed::Params{Vec3d(x, 0, 0), Mat3d::Identity()});
    m.connect(world.frame_b, rod.frame_a);
    m.connect(rod.frame_b, wall.frame_b);
    if (x == 1.0) {
      const Dae dae = assemble(m);
      EXPECT_THAT(
          dae.structure().to_text(),
          AllOf(HasSubstr("cut at rod.frame_b"), HasSubstr("constraints, in wall.frame_b: none"),
                HasSubstr("r[1], r[2], r[3], phi[1], phi[2], phi[3]")));
    } else {
      EXPECT_THAT(assembly_error(m),
                  AllOf(HasSubstr("cannot close"), HasSubstr("r[1]"), HasSubstr("off by -0.25 m")));
    }
  }
}

TEST(Loops, PrescribedMotionsThatBreakALoopAreRefused) {
  // a rigid link between two prismatic drives: nothing in the loop is free, so its constraints
  // are all redundant at the start; the same motion at both ends keeps them, another breaks
  // them and is refused, naming the drives
  for (double A_b : {0.1, 0.05}) {
    Model m;
    auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
    auto& ground_b = m.add<Fixed>("ground_b", Fixed::Params{Vec3d(1, 0, 0), Mat3d::Identity()});
    Prismatic::Params pa, pb;
    pa.n = pb.n = Vec3d(0, 1, 0);
    pa.axis.motion = TimeFunction::sine(0.1, 10.0);
    pb.axis.motion = TimeFunction::sine(A_b, 10.0);
    auto& drive_a = m.add<Prismatic>("drive_a", pa);
    auto& drive_b = m.add<Prismatic>("drive_b", pb);
    BodyShape::Params bp;
    bp.r_AB = Vec3d(1, 0, 0);
    auto& link = m.add<BodyShape>("link", bp);
    m.connect(world.frame_b, drive_a.frame_a);
    m.connect(drive_a.frame_b, link.frame_a);
    m.connect(ground_b.frame_b, drive_b.frame_a);
    m.connect(drive_b.frame_b, link.frame_b);
    if (A_b == 0.1) {
      EXPECT_NO_THROW(assemble(m));
      continue;
    }
    EXPECT_THAT(assembly_error(m), AllOf(HasSubstr("drive_a"), HasSubstr("drive_b"),
                                         HasSubstr("over-constrain"), HasSubstr("r[2]")));
  }
}

TEST(Loops, ALoopClosedAHalfTurnOffIsRefused) {
  // the rotation residual vee(skew(T_a·T_bᵀ)) is zero for a half turn too: two clamps that
  // meet turned by 180° about z are not a closed loop
  Model m;
  auto& world = m.add<World>("world");
  auto& rod = m.add<FixedTranslation>("rod", FixedTranslation::Params{Vec3d::Zero()});
  auto& wall =
      m.add<Fixed>("wall", Fixed::Params{Vec3d::Zero(), axis_rotation(Vec3d(0, 0, 1), kPi)});
  m.connect(world.frame_b, rod.frame_a);
  m.connect(rod.frame_b, wall.frame_b);
  EXPECT_THAT(assembly_error(m), AllOf(HasSubstr("rod.frame_b"), HasSubstr("180 degrees"),
                                       HasSubstr("wrong way round")));
}

TEST(Loops, TwoLoopsAndSegmentedBeamsCloseAlike) {
  // two clamped–clamped beams in one model are two cuts; halves made of two FFRF segments
  // each close the same way: each mid-span deflection is P·L³/(192·E·I)
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  const double w = mid_span_closed_form(1000.0, 1.0, 70e9, 0.05);
  for (int k = 1; k <= 2; ++k) {
    const std::string n = std::to_string(k);
    const double z = 2.0 * k;  // the two beams side by side
    auto& left = m.add<Fixed>("left" + n, Fixed::Params{Vec3d(0, 0, z), Mat3d::Identity()});
    auto& right = m.add<Fixed>("right" + n, Fixed::Params{Vec3d(1, 0, z), Mat3d::Identity()});
    DynBeam::Params half;
    half.beam.L = 0.5;
    half.beam.nelm = 3;
    half.segments = k;  // the second beam's halves are two segments each
    auto& h1 = m.add<DynBeam>("a" + n, half);
    auto& h2 = m.add<DynBeam>("b" + n, half);
    auto& load = m.add<WorldForce>(
        "load" + n,
        WorldForce::Params{{TimeFunction(), TimeFunction::constant(-1000.0), TimeFunction()}});
    m.connect(left.frame_b, h1.frame_a);
    m.connect(h1.frame_b, h2.frame_a);
    m.connect(h2.frame_b, right.frame_b);
    m.connect(h1.frame_b, load.frame_b);
  }
  const Dae dae = assemble(m);
  EXPECT_THAT(dae.structure().to_text(),
              AllOf(HasSubstr("cut at b1.frame_b"), HasSubstr("cut at b2.frame_b")));
  const StaticResult s = solve_static(dae);
  EXPECT_NEAR(s.y[dae.find("a1.frame_b.r_0[2]")], -w, 1e-9 * w);
  // the segmented beam is geometrically nonlinear across its segment joints: held at both
  // ends it also carries the membrane stretch of its deflection, relative (w/h)² = 8e-6
  EXPECT_NEAR(s.y[dae.find("a2.frame_b.r_0[2]")], -w, 2e-5 * w);
  EXPECT_GT(std::abs(s.y[dae.find("a2.frame_b.r_0[2]")] + w), 1e-12 * w);  // not the same DAE
}

TEST(Loops, AFreeFloatingLoopKeepsItsConstraints) {
  // a four-bar with no ground, tumbling in space: its root body carries six rigid states, and
  // the loop's constraints hold as on the ground
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto link = [&](const std::string& name, double l) -> BodyShape& {
    BodyShape::Params b;
    b.r_AB = Vec3d(l, 0, 0);
    b.mass.m = l;
    b.mass.r_CM = Vec3d(l / 2, 0, 0);
    b.mass.I = Vec3d(1e-3, l * l * l / 12, l * l * l / 12).asDiagonal();
    if (name == "base") {  // the root, started turning about all three axes
      b.start.w_a = Vec3d(0.3, -0.2, 1.0);
      b.start.v_0 = Vec3d(0.1, 0, 0);
    }
    return m.add<BodyShape>(name, b);
  };
  auto hinge = [&](const std::string& name, double phi, double w) -> Revolute& {
    Revolute::Params r;
    r.axis.start = phi;
    r.axis.rate_start = w;
    return m.add<Revolute>(name, r);
  };
  // a parallelogram: base 1 m along x, cranks 0.5 m at 90°, coupler 1 m back along −x
  auto& base = link("base", 1.0);
  auto& crank = link("crank", 0.5);
  auto& coupler = link("coupler", 1.0);
  auto& rocker = link("rocker", 0.5);
  auto& j1 = hinge("j1", kPi / 2, 2.0);
  auto& j2 = hinge("j2", kPi / 2, 0.0);
  auto& j3 = hinge("j3", kPi / 2, 0.0);
  auto& j4 = hinge("j4", kPi / 2, 0.0);
  m.connect(base.frame_a, j1.frame_a);
  m.connect(j1.frame_b, crank.frame_a);
  m.connect(crank.frame_b, j2.frame_a);
  m.connect(j2.frame_b, coupler.frame_a);
  m.connect(coupler.frame_b, j3.frame_a);
  m.connect(j3.frame_b, rocker.frame_a);
  m.connect(rocker.frame_b, j4.frame_a);
  m.connect(j4.frame_b, base.frame_b);
  const Dae dae = assemble(m);
  EXPECT_THAT(dae.structure().to_text(),
              AllOf(HasSubstr("free, root base"), HasSubstr("cut at j4.frame_b")));
  const Trajectory t = simulate_into_memory(dae, tight(1.0, 1e-2));
  ASSERT_EQ(t.t.back(), 1.0);
  // the outputs are projected onto F = 0 to a backward error of 1e-3·rtol = 1e-13 of each
  // row's terms (about 1 m, 1 m/s): 1e-12 leaves a factor of 10
  const auto [p, v] = closure_residuals(t, "j4.frame_b", "base.frame_b");
  EXPECT_LT(p, 1e-12);
  EXPECT_LT(v, 1e-12);
}

TEST(Loops, AStartRateOfADependentCoordinateIsKeptIfItCanBeAndNamedIfNot) {
  // a grounded parallelogram (one degree of freedom): a start rate on the crank alone (or on
  // the cut joint alone) keeps that joint independent and the rate is used; start rates on two
  // joints cannot both be kept, and the report names the one that is not
  for (int rated : {1, 2, 4}) {  // 4: the rate on the cut joint j4
    Model m;
    auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
    auto& base = m.add<FixedTranslation>("base", FixedTranslation::Params{Vec3d(1, 0, 0)});
    m.connect(world.frame_b, base.frame_a);
    std::vector<Frame*> ends;
    auto link = [&](const std::string& name, const Vec3d& r) -> BodyShape& {
      BodyShape::Params b;
      b.r_AB = r;
      b.mass.r_CM = r / 2;
      return m.add<BodyShape>(name, b);
    };
    Revolute::Params r1, r2, r3, r4;
    r1.axis.start = r2.axis.start = r3.axis.start = r4.axis.start = 0.0;
    r1.axis.start = kPi / 2;
    r2.axis.start = -kPi / 2;
    r3.axis.start = -kPi / 2;
    r4.axis.start = kPi / 2;
    if (rated != 4) r1.axis.rate_start = 2.0;
    if (rated == 2) r2.axis.rate_start = 1.0;
    if (rated == 4) r4.axis.rate_start = -2.0;
    auto& j1 = m.add<Revolute>("j1", r1);
    auto& j2 = m.add<Revolute>("j2", r2);
    auto& j3 = m.add<Revolute>("j3", r3);
    auto& j4 = m.add<Revolute>("j4", r4);
    auto& crank = link("crank", Vec3d(0.5, 0, 0));
    auto& coupler = link("coupler", Vec3d(1, 0, 0));
    auto& rocker = link("rocker", Vec3d(0.5, 0, 0));
    m.connect(world.frame_b, j1.frame_a);
    m.connect(j1.frame_b, crank.frame_a);
    m.connect(crank.frame_b, j2.frame_a);
    m.connect(j2.frame_b, coupler.frame_a);
    m.connect(coupler.frame_b, j3.frame_a);
    m.connect(j3.frame_b, rocker.frame_a);
    m.connect(rocker.frame_b, j4.frame_a);
    m.connect(j4.frame_b, base.frame_b);
    const Dae dae = assemble(m);
    const std::string text = dae.structure().to_text();
    if (rated == 1 || rated == 4) {
      const std::string kept = rated == 1 ? "states: j1.phi j1.w" : "states: j4.phi j4.w";
      EXPECT_THAT(text, AllOf(HasSubstr(kept), Not(HasSubstr("start rates not kept"))));
    } else {  // one of the two stays independent, and the other's rate is named
      const bool j1 = text.find("states: j1.phi j1.w") != std::string::npos;
      EXPECT_TRUE(j1 || text.find("states: j2.phi j2.w") != std::string::npos) << text;
      EXPECT_THAT(text, HasSubstr(std::string("start rates not kept (a dependent coordinate's "
                                              "rate follows from the independent ones): ") +
                                  (j1 ? "j2.w = 1" : "j1.w = 2")));
    }
  }
}

TEST(Loops, ARedundantConstraintThatStopsHoldingIsWarnedAbout) {
  // the planar cut's dropped r[3]: 1 mm out of plane on a solution is the loop open there
  LoopCut cut("rev4.cut", {true, true, false, false, false, true});
  cut.prepare(false, Vec3d::Zero());
  std::vector<double> y(cut.n_local(), 0.0), yp(cut.n_local(), 0.0);
  for (const Frame* f : cut.frames())
    for (int k = 0; k < 3; ++k) y[f->local() + FrameLayout::T + 4 * k] = 1.0;  // T = I
  std::vector<std::string> warnings;
  cut.check_solution(Eval<double>(y.data(), yp.data(), 0.0), warnings);
  EXPECT_TRUE(warnings.empty());
  y[cut.frame_a.local() + FrameLayout::r_0 + 2] = 1e-3;
  cut.check_solution(Eval<double>(y.data(), yp.data(), 0.0), warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], AllOf(HasSubstr("rev4.cut"), HasSubstr("r[3]"), HasSubstr("0.001 m")));
}

}  // namespace
}  // namespace flexframe::test
