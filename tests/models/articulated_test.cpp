// Free articulated systems and joints against closed forms and conservation laws: a free two-body
// system in zero gravity (energy, linear and angular momentum), a sprung prismatic under gravity,
// flipped joints (the tree rooted at frame_b), the choice of root, heavy parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A tumbling base (BodyShape, the root) with an arm on a skew revolute, in zero gravity.
struct FreeTwoBody {
  Model m;
  MassProperties base_mass, arm_mass;
  Dae dae;
  explicit FreeTwoBody(bool arm_has_start = false) : dae(build(arm_has_start)) {}
  Dae build(bool arm_has_start) {
    m.add<World>("world", World::Params{Vec3d::Zero()});
    BodyShape::Params bp;
    bp.r_AB = Vec3d(0.4, 0.1, -0.2);
    bp.mass.m = 3.0;
    bp.mass.r_CM = Vec3d(0.2, 0.05, -0.1);
    bp.mass.I = (Mat3d() << 0.05, 0.004, 0.0, 0.004, 0.08, -0.003, 0.0, -0.003, 0.1).finished();
    bp.start.v_0 = Vec3d(0.3, -0.2, 0.5);
    bp.start.w_a = Vec3d(0.7, -1.2, 2.0);
    bp.start.T = axis_rotation(Vec3d(1, 1, 0), 0.3);
    base_mass = bp.mass;
    auto& base = m.add<BodyShape>("base", bp);
    Revolute::Params rp;
    rp.n = Vec3d(0.3, 1.0, 0.4);
    rp.axis.start = 0.5;
    rp.axis.rate_start = -1.5;
    auto& hinge = m.add<Revolute>("hinge", rp);
    RigidBody::Params ap;
    ap.mass.m = 1.2;
    ap.mass.r_CM = Vec3d(0.0, -0.3, 0.2);
    ap.mass.I = Vec3d(0.02, 0.01, 0.025).asDiagonal();
    if (arm_has_start) ap.start.v_0 = Vec3d(1, 0, 0);
    arm_mass = ap.mass;
    auto& arm = m.add<RigidBody>("arm", ap);
    m.connect(base.frame_b, hinge.frame_a);
    m.connect(hinge.frame_b, arm.frame_a);
    return assemble(m);
  }
};

TEST(FreeArticulatedBody, ConservesEnergyAndMomentaInZeroGravity) {
  FreeTwoBody s;
  EXPECT_EQ(s.dae.structure().roots, std::vector<std::string>{"base"});
  const auto tr = test::simulate_into_memory(s.dae, test::tight(2.0));
  double e0 = 0, worst_e = 0, worst_p = 0, worst_l = 0;
  Vec3d p0 = Vec3d::Zero(), l0 = Vec3d::Zero();
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    double e = 0;
    Vec3d p = Vec3d::Zero(), l = Vec3d::Zero();
    for (auto [frame, mass] :
         {std::pair{"base.frame_a", &s.base_mass}, {"arm.frame_a", &s.arm_mass}}) {
      const test::FrameState f = test::frame_state(tr, frame, k);
      const Vec3d r_cm = f.r + f.T.transpose() * mass->r_CM;
      const Vec3d v_cm = f.v + f.T.transpose() * f.w.cross(mass->r_CM);
      e += 0.5 * mass->m * v_cm.squaredNorm() + 0.5 * f.w.dot(mass->I * f.w);
      p += mass->m * v_cm;
      l += r_cm.cross(mass->m * v_cm) + f.T.transpose() * (mass->I * f.w);  // about the origin
    }
    if (k == 0) e0 = e, p0 = p, l0 = l;
    worst_e = std::max(worst_e, std::abs(e - e0) / e0);
    worst_p = std::max(worst_p, (p - p0).norm() / p0.norm());
    worst_l = std::max(worst_l, (l - l0).norm() / l0.norm());
  }
  // rtol 1e-10 over 2 s of tumbling: conservation to 1e-7 catches any wrong sign or missing
  // gyroscopic term, which would show at the 1e-2 level
  EXPECT_LT(worst_e, 1e-7);
  EXPECT_LT(worst_p, 1e-7);
  EXPECT_LT(worst_l, 1e-7);
}

TEST(FreeArticulatedBody, JacobianMatchesCentralDifferences) {
  FreeTwoBody s;  // the root BodyShape has 73 local variables: two structural chunks of 64
  const auto [y, yp] = test::perturbed_state(s.dae, 3, 0.3);
  for (double cj : {0.0, 1.0, 250.0})
    EXPECT_LT(test::jacobian_mismatch(s.dae, 0.2, cj, y, yp), 1e-7);
}

TEST(FreeArticulatedBody, RootIsTheBodyGivenAStartAndOnlyOneMayBe) {
  try {
    FreeTwoBody both(true);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("both give a start state"));
  }
}

TEST(SprungPrismatic, OscillatesAboutTheStaticDeflection) {
  // vertical slide, spring c, mass m released at s = 0: s(t) = −(m·g/c)·(1 − cos ωt), ω² = c/m
  const double c = 400.0, mass = 2.0, g = 9.81, w = std::sqrt(c / mass);
  Model m;
  auto& world = m.add<World>("world");
  Prismatic::Params sp;
  sp.n = Vec3d(0, 1, 0);
  sp.axis.c = c;
  auto& slide = m.add<Prismatic>("slide", sp);
  RigidBody::Params bp;
  bp.mass.m = mass;
  auto& body = m.add<RigidBody>("body", bp);
  m.connect(world.frame_b, slide.frame_a);
  m.connect(slide.frame_b, body.frame_a);
  Dae dae = assemble(m);
  const auto tr = test::simulate_into_memory(dae, test::tight(1.0));
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    worst =
        std::max(worst, std::abs(tr("slide.s", k) + mass * g / c * (1 - std::cos(w * tr.t[k]))));
  // relative to the swing; the global error after 2¼ periods is ~100·rtol (it falls with rtol:
  // 6e-7, 1e-8, 3e-10 at rtol 1e-8, 1e-10, 1e-12), a wrong spring or mass term gives 1e-2
  EXPECT_LT(worst / (2 * mass * g / c), 1e-7);
  EXPECT_NEAR(solve_static(dae).y[dae.find("slide.s")], -mass * g / c, 1e-12);
}

/// A pendulum whose revolute is held at frame_b (by World or by a Fixed) and carries the body at
/// frame_a: the tree is rooted at frame_b, and the same residuals must give the same motion.
Dae flipped_pendulum(Model& m, bool with_fixed) {
  auto& world = m.add<World>("world");
  Revolute::Params rp;
  rp.axis.start = -60.0 * kDeg;  // frame_a turns by −phi relative to frame_b
  auto& rev = m.add<Revolute>("rev", rp);
  RigidBody::Params bp;
  bp.mass.r_CM = Vec3d(0, -1, 0);
  bp.mass.I = Mat3d::Zero();
  auto& body = m.add<RigidBody>("body", bp);
  if (with_fixed) {
    auto& hinge = m.add<Fixed>("hinge");
    m.connect(hinge.frame_b, rev.frame_b);
  } else {
    m.connect(world.frame_b, rev.frame_b);
  }
  m.connect(rev.frame_a, body.frame_a);
  return assemble(m);
}

TEST(FlippedJoint, PendulumHeldAtFrameBSwingsLikeTheForwardOne) {
  auto forward = test::assemble_named("Pendulum", {{"phi0", 60.0}});
  const auto tf = test::simulate_into_memory(forward.dae, test::tight(3.0));
  for (bool with_fixed : {false, true}) {
    Model m;
    Dae dae = flipped_pendulum(m, with_fixed);
    const auto tr = test::simulate_into_memory(dae, test::tight(3.0));
    ASSERT_EQ(tr.t.size(), tf.t.size());
    double worst_phi = 0.0, worst_r = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      worst_phi = std::max(worst_phi, std::abs(tr("rev.phi", k) + tf("rev.phi", k)));
      // the body's frame sits at the hinge in both; its orientation carries the swing
      worst_r = std::max(worst_r,
                         std::abs(tr("body.frame_a.R.T[1,2]", k) - tf("body.frame_a.R.T[1,2]", k)));
    }
    // different DAEs, both solved at rtol 1e-10: they agree to about their global error after
    // 2 periods (1e-8); a sign error in the reversed kinematics would show at order 1
    EXPECT_LT(worst_phi, 1e-7) << (with_fixed ? "Fixed" : "World");
    EXPECT_LT(worst_r, 1e-7);
  }
}

TEST(HeavyParameters, LongHeavyChainsInitialiseRunAndSettle) {
  // consistent initialisation and the static solve must not depend on the units' sizes
  auto a = test::assemble_named("PendulumChain", {{"n", 100.0}, {"m", 10.0}});
  SolverOptions o;
  o.t_end = 0.05;
  EXPECT_NO_THROW(test::simulate_into_memory(a.dae, o));
  auto b = test::assemble_named("PendulumChain", {{"n", 5.0}, {"m", 1000.0}});
  const StaticResult s = solve_static(b.dae);
  for (int i = 1; i <= 5; ++i)
    EXPECT_NEAR(s.y[b.dae.find("rev" + std::to_string(i) + ".phi")], 0.0, 1e-9);
}

TEST(PrescribedMotion, AStepIsRefused) {
  Model m;
  auto& world = m.add<World>("world");
  Prismatic::Params sp;
  sp.axis.motion = TimeFunction::step(0.1, 0.5);
  auto& slide = m.add<Prismatic>("slide", sp);
  auto& body = m.add<RigidBody>("body");
  m.connect(world.frame_b, slide.frame_a);
  m.connect(slide.frame_b, body.frame_a);
  try {
    assemble(m);
    FAIL() << "expected a ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), HasSubstr("slide.axis.motion"));
  }
}

}  // namespace
}  // namespace flexframe
