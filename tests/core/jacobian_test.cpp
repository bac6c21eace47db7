// The exact AD Jacobian dF/dy + cj·dF/dy' against central differences of the residual, over the
// whole matrix (so a missing pattern entry fails too), at perturbed, non-consistent states.
#include <gtest/gtest.h>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_rotation.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

class JacobianOfModel : public ::testing::TestWithParam<const char*> {};

TEST_P(JacobianOfModel, MatchesCentralDifferences) {
  // The reduced DAE (the assigned unknowns eliminated by the chain rule) and the full one (every
  // component's own AD): SlidingMass reduces to nothing, its motion being all prescribed.
  for (bool reduce : {true, false}) {
    AssembleOptions options;
    options.reduce = reduce;
    auto a = test::assemble_named(GetParam(), {}, options);
    const auto [y, yp] = test::perturbed_state(a.dae, 42, 0.3);
    // central differences with h ≈ 1e-6 are accurate to ~1e-9 here; 1e-7 leaves margin
    for (double cj : {0.0, 1.0, 250.0})
      EXPECT_LT(test::jacobian_mismatch(a.dae, 0.013, cj, y, yp), 1e-7)
          << "cj = " << cj << (reduce ? ", reduced" : ", full");
  }
}

/// Every component kind in one model: a sprung, damped, driven slider carrying a body shape, a
/// sprung hinge and a body, with world- and frame-resolved loads, and a Fixed with its own body.
TEST(Jacobian, EveryComponentKindMatchesCentralDifferences) {
  Model m;
  auto& world = m.add<World>("world");
  Prismatic::Params sp;
  sp.n = Vec3d(1, 0.2, 0);
  sp.axis = {0.1, 0.3, 50.0, 0.05, 2.0, TimeFunction::sine(3.0, 2.0), {}};
  auto& slider = m.add<Prismatic>("slider", sp);
  BodyShape::Params bs;
  bs.r_AB = Vec3d(0.3, -0.4, 0.1);
  bs.mass.r_CM = Vec3d(0.1, -0.2, 0.05);
  bs.mass.I = (Mat3d() << 0.02, 0.001, 0, 0.001, 0.03, 0.002, 0, 0.002, 0.04).finished();
  auto& shape = m.add<BodyShape>("shape", bs);
  Revolute::Params rp;
  rp.n = Vec3d(0.2, 0.1, 1.0);
  rp.axis = {0.4, -1.0, 3.0, 0.0, 0.5, TimeFunction::step(1.0, 0.01), {}};
  auto& hinge = m.add<Revolute>("hinge", rp);
  RigidBody::Params bp;
  bp.mass.r_CM = Vec3d(0, -0.5, 0.1);
  auto& body = m.add<RigidBody>("body", bp);
  auto& push = m.add<WorldForce>(
      "push", WorldForce::Params{{TimeFunction::constant(1.0), TimeFunction::sine(2.0, 1.0),
                                  TimeFunction::constant(-0.5)}});
  auto& twist =
      m.add<FrameTorque>("twist", FrameTorque::Params{{TimeFunction::constant(0.3), TimeFunction(),
                                                       TimeFunction::constant(0.1)}});
  auto& spin = m.add<WorldTorque>(
      "spin", WorldTorque::Params{{TimeFunction(), TimeFunction::constant(0.2), TimeFunction()}});
  auto& shove = m.add<FrameForce>(
      "shove", FrameForce::Params{{TimeFunction::constant(0.4), TimeFunction(), TimeFunction()}});
  // rigid offsets between them: a translation, and a rotation about a skew axis
  auto& offset = m.add<FixedTranslation>("offset", FixedTranslation::Params{Vec3d(0.1, 0, 0.2)});
  auto& turn = m.add<FixedRotation>(
      "turn", FixedRotation::Params{Vec3d(0.05, 0.1, -0.2), Vec3d(1, -2, 0.5), 0.8});
  m.connect(world.frame_b, slider.frame_a);
  m.connect(slider.frame_b, offset.frame_a);
  m.connect(offset.frame_b, shape.frame_a);
  m.connect(shape.frame_b, hinge.frame_a);
  m.connect(hinge.frame_b, turn.frame_a);
  m.connect(turn.frame_b, body.frame_a);
  m.connect(body.frame_a, push.frame_b);
  m.connect(shape.frame_b, twist.frame_b);
  m.connect(body.frame_a, spin.frame_b);
  m.connect(shape.frame_a, shove.frame_b);
  Dae dae = assemble(m);
  const auto [y, yp] = test::perturbed_state(dae, 7, 0.3);
  for (double cj : {0.0, 1.0, 250.0})
    EXPECT_LT(test::jacobian_mismatch(dae, 0.37, cj, y, yp), 1e-7) << "cj = " << cj;
  // and the model runs: 1 s of motion with every load active
  SolverOptions o;
  o.t_end = 1.0;
  EXPECT_NO_THROW(test::simulate_into_memory(dae, o));
}

INSTANTIATE_TEST_SUITE_P(AllModels, JacobianOfModel,
                         ::testing::Values("Pendulum", "ReversedPendulum", "FreeFall",
                                           "SlidingMass", "PendulumChain"));

}  // namespace
}  // namespace flexframe
