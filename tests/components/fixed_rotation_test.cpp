// FixedRotation against closed forms and against the same physics described without it: a beam
// hung from a quarter turn stretches under its own weight; a body behind a fixed rotation swings
// exactly like the same body with its mass properties transformed into the hinge's frame, forwards
// and with the rotation connected the other way round.
#include "flexframe/components/fixed_rotation.hpp"

#include <gtest/gtest.h>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(FixedRotation, ABeamHungFromAQuarterTurnStretchesByItsOwnWeight) {
  // a DynBeam lies along its frame_a's x axis: turned by −90° about z, x points down (−y, along
  // gravity), so the beam hangs and stretches; +90° would stand it up and compress it
  Model m;
  auto& world = m.add<World>("world");
  auto& turn =
      m.add<FixedRotation>("turn", FixedRotation::Params{Vec3d::Zero(), Vec3d(0, 0, 1), -kPi / 2});
  DynBeam::Params p;
  p.beam.L = 2.0;
  p.beam.nelm = 4;
  auto& beam = m.add<DynBeam>("beam", p);
  m.connect(world.frame_b, turn.frame_a);
  m.connect(turn.frame_b, beam.frame_a);
  const Dae dae = assemble(m);
  const StaticResult s = solve_static(dae);
  // a bar hanging under its own weight stretches by δ = ρ·g·L²/(2E) (linear axial elements are
  // exact at the nodes for a uniform load); 1e-9 relative is the static solve's tolerance
  const double delta = p.beam.rho * 9.81 * p.beam.L * p.beam.L / (2.0 * p.beam.E);
  EXPECT_NEAR(s.y[dae.find("beam.u_b[1]")], delta, 1e-9 * delta);
  EXPECT_NEAR(s.y[dae.find("beam.u_b[2]")], 0.0, 1e-9 * delta);  // no bending: the load is axial
  EXPECT_NEAR(s.y[dae.find("beam.frame_b.r_0[2]")], -(p.beam.L + delta), 1e-9 * delta);
  EXPECT_NEAR(s.y[dae.find("beam.frame_b.r_0[1]")], 0.0, 1e-9 * delta);
  // the world holds the beam's weight, handed through the rotation: f_a = −R_relᵀ·f_b
  const double weight = p.beam.rho * p.beam.section.A * p.beam.L * 9.81;
  EXPECT_NEAR(s.y[dae.find("world.frame_b.f[2]")], -weight, 1e-9 * weight);
}

/// A body behind a fixed rotation, or the same body at frame_a with r_CM and I transformed.
struct Swing {
  FixedRotation::Params rot{Vec3d(0.2, -0.1, 0.05), Vec3d(1, 2, 3).normalized(), 0.7};
  MassProperties body_b{2.0, Vec3d(0.1, 0.3, -0.2), Mat3d::Zero()};
  Swing() { body_b.I << 0.03, 0.004, -0.002, 0.004, 0.05, 0.001, -0.002, 0.001, 0.04; }
};

enum class Form { kRotated, kTransformed, kReversed };

std::unique_ptr<Model> swing(const Swing& s, Form form) {
  auto m = std::make_unique<Model>();
  auto& world = m->add<World>("world");
  Revolute::Params hp;
  hp.n = Vec3d(0.3, 0, 1);  // tilted: the swing is three-dimensional
  hp.axis.start = 0.4;
  auto& hinge = m->add<Revolute>("hinge", hp);
  m->connect(world.frame_b, hinge.frame_a);
  const Mat3d R = planar_rotation<double>(s.rot.n, s.rot.angle);
  RigidBody::Params bp;
  bp.mass = s.body_b;
  if (form == Form::kTransformed) {  // r_CM and I resolved in the hinge's frame
    bp.mass.r_CM = s.rot.r + R.transpose() * s.body_b.r_CM;
    bp.mass.I = R.transpose() * s.body_b.I * R;
    m->connect(hinge.frame_b, m->add<RigidBody>("body", bp).frame_a);
    return m;
  }
  auto& body = m->add<RigidBody>("body", bp);
  if (form == Form::kRotated) {
    auto& rot = m->add<FixedRotation>("rot", s.rot);
    m->connect(hinge.frame_b, rot.frame_a);
    m->connect(rot.frame_b, body.frame_a);
  } else {
    // the inverse rotation, from the body to the hinge: the hinge's origin seen from the body's
    // frame is −R·r, and the turn about the same axis (fixed by the rotation) goes back
    auto& rot =
        m->add<FixedRotation>("rot", FixedRotation::Params{-R * s.rot.r, s.rot.n, -s.rot.angle});
    m->connect(body.frame_a, rot.frame_a);
    m->connect(rot.frame_b, hinge.frame_b);
  }
  return m;
}

TEST(FixedRotation, ABodyBehindItSwingsLikeTheSameBodyTransformedIntoTheHingeFrame) {
  const Swing s;
  const Mat3d R = planar_rotation<double>(s.rot.n, s.rot.angle);
  const SolverOptions o = test::tight(1.0, 1e-2);
  const auto reference_model = swing(s, Form::kTransformed);
  const Dae reference_dae = assemble(*reference_model);
  const auto ref = test::simulate_into_memory(reference_dae, o);
  for (Form form : {Form::kRotated, Form::kReversed}) {
    SCOPED_TRACE(form == Form::kRotated ? "rotated" : "reversed");
    const auto model = swing(s, form);
    const Dae dae = assemble(*model);
    const auto tr = test::simulate_into_memory(dae, o);
    ASSERT_EQ(tr.t.size(), ref.t.size());
    double phi_range = 0.0, phi_err = 0.0, f_err = 0.0, t_err = 0.0, f_max = 0.0, kin_err = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      phi_range = std::max(phi_range, std::abs(ref("hinge.phi", k) - ref("hinge.phi", 0)));
      phi_err = std::max(phi_err, std::abs(tr("hinge.phi", k) - ref("hinge.phi", k)));
      for (int i = 1; i <= 3; ++i) {
        const std::string j = "[" + std::to_string(i) + "]";
        f_max = std::max(f_max, std::abs(ref("hinge.frame_b.f" + j, k)));
        f_err =
            std::max(f_err, std::abs(tr("hinge.frame_b.f" + j, k) - ref("hinge.frame_b.f" + j, k)));
        t_err =
            std::max(t_err, std::abs(tr("hinge.frame_b.t" + j, k) - ref("hinge.frame_b.t" + j, k)));
      }
      // the body's frame is where the closed form puts it, at all three levels
      const auto a = test::frame_state(tr, "hinge.frame_b", k);
      const auto b = test::frame_state(tr, "body.frame_a", k);
      kin_err = std::max(
          {kin_err, (b.r - a.r - a.T.transpose() * s.rot.r).norm(), (b.T - R * a.T).norm(),
           (b.v - a.v - a.T.transpose() * a.w.cross(s.rot.r)).norm(), (b.w - R * a.w).norm()});
    }
    EXPECT_GT(phi_range, 0.5);  // it swings
    // both at rtol 1e-10: their global errors, some 1e-9 over a second, bound the difference
    EXPECT_LT(phi_err, 1e-7 * phi_range);
    // the cut flows at the hinge see the whole body through the rotation (f and t balance)
    EXPECT_LT(f_err, 1e-6 * f_max);
    EXPECT_LT(t_err, 1e-6 * f_max);
    EXPECT_LT(kin_err, 1e-9);  // stated equations, solved to Newton's tolerance
  }
}

TEST(FixedRotation, RefusesAZeroOrNonFiniteAxisAndAngle) {
  auto refused = [](const FixedRotation::Params& p) {
    Model m;
    auto& world = m.add<World>("world");
    auto& rot = m.add<FixedRotation>("rot", p);
    m.connect(world.frame_b, rot.frame_a);
    m.connect(rot.frame_b, m.add<RigidBody>("body", RigidBody::Params{}).frame_a);
    try {
      assemble(m);
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused({Vec3d::Zero(), Vec3d::Zero(), 1.0}).find("rot.n"), std::string::npos);
  EXPECT_NE(refused({Vec3d::Zero(), Vec3d(0, 0, 1), NAN}).find("rot.angle"), std::string::npos);
  EXPECT_NE(refused({Vec3d(0, INFINITY, 0), Vec3d(0, 0, 1), 0.0}).find("rot.r[2]"),
            std::string::npos);
}

}  // namespace
}  // namespace flexframe
