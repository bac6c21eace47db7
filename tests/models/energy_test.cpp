// The energy outputs (E_kin, E_el, E_pot of bodies and beams, power of loads) and the energy
// balance they must obey: an undamped, unloaded scene whose beams' frame_b connections move.
#include <gtest/gtest.h>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/assembler.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

/// Three undamped beams in a chain with a tip body, swinging from a free revolute under gravity,
/// released horizontal at rest: the beams bend, their frame_b connections move and turn.
std::unique_ptr<Model> swinging_chain() {
  auto m = std::make_unique<Model>();
  auto& world = m->add<World>("world");  // g = (0, −9.81, 0)
  Revolute::Params hp;
  hp.n = Vec3d(0.5, 0, 1);  // tilted: the swing is three-dimensional, the beams bend and twist
  auto& hub = m->add<Revolute>("hub", hp);
  m->connect(world.frame_b, hub.frame_a);
  const Frame* previous = &hub.frame_b;
  for (int i = 1; i <= 3; ++i) {
    DynBeam::Params p;
    p.beam.L = 0.4;
    p.beam.nelm = 1;
    p.beam.E = 7e8;  // soft, so that the beams bend visibly and the stiff modes stay slow
    p.beam.G = 2.6e8;
    p.beam.section = CrossSection::rectangle(0.02, 0.02);
    auto& beam = m->add<DynBeam>("beam" + std::to_string(i), p);  // undamped by default
    m->connect(*previous, beam.frame_a);
    previous = &beam.frame_b;
  }
  RigidBody::Params bp;
  bp.mass.m = 0.5;
  bp.mass.r_CM = Vec3d(0.05, 0.03, 0.02);  // off the axis: it twists the chain
  bp.mass.I = Vec3d(1e-4, 2e-4, 2e-4).asDiagonal();
  auto& body = m->add<RigidBody>("body", bp);
  m->connect(*previous, body.frame_a);
  return m;
}

double total_energy(const test::Trajectory& tr, std::size_t k) {
  double e = tr("body.E_kin", k) + tr("body.E_pot", k);
  for (int i = 1; i <= 3; ++i) {
    const std::string b = "beam" + std::to_string(i);
    e += tr(b + ".E_kin", k) + tr(b + ".E_el", k) + tr(b + ".E_pot", k);
  }
  return e;
}

TEST(EnergyBalance, UndampedChainWithATipBodySwingingUnderGravityConservesEnergy) {
  const auto m = swinging_chain();
  const Dae dae = assemble(*m);
  SolverOptions o = test::tight(1.0, 1e-2);
  const auto tr = test::simulate_into_memory(dae, o);
  double drift = 0.0, kinetic = 0.0, elastic = 0.0;
  const double e0 = total_energy(tr, 0);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    drift = std::max(drift, std::abs(total_energy(tr, k) - e0));
    double kin = tr("body.E_kin", k), el = 0.0;
    for (int i = 1; i <= 3; ++i) {
      kin += tr("beam" + std::to_string(i) + ".E_kin", k);
      el += tr("beam" + std::to_string(i) + ".E_el", k);
    }
    kinetic = std::max(kinetic, kin);
    elastic = std::max(elastic, el);
  }
  // the scene exchanges energy: the swing converts potential into kinetic energy, and the beams
  // store a quarter of it elastically; the balance must hold to 1e-6 of the largest kinetic
  // energy. Measured at rtol 1e-10: 1.1e-11. With the thesis's torque port (exact to first order
  // only, exact_torque_port = false) the same scene drifts by 7.4e-5, so the port is what holds it
  // (a planar swing cannot tell the two apart: the hinge is tilted for that)
  EXPECT_GT(kinetic, 1.0);
  EXPECT_GT(elastic, 1e-4 * kinetic);
  EXPECT_LT(drift, 1e-6 * kinetic) << "kinetic " << kinetic << ", elastic " << elastic;
}

TEST(EnergyOutputs, ABodyFallingFreelyTradesPotentialForKineticEnergy) {
  // closed form: from rest, E_kin(t) = ½·m·(g·t)² and E_pot(t) = E_pot(0) − E_kin(t)
  Model m;
  m.add<World>("world");
  RigidBody::Params bp;
  bp.mass.m = 2.0;
  auto& body = m.add<RigidBody>("body", bp);
  (void)body;
  const Dae dae = assemble(m);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.5, 0.1));
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double v = 9.81 * tr.t[k];
    EXPECT_NEAR(tr("body.E_kin", k), 0.5 * 2.0 * v * v, 1e-8) << tr.t[k];
    EXPECT_NEAR(tr("body.E_pot", k), tr("body.E_pot", 0) - 0.5 * 2.0 * v * v, 1e-8) << tr.t[k];
  }
}

TEST(EnergyOutputs, AWorldForcesPowerIsForceTimesVelocity) {
  // a 2 kg body pushed by 4 N along x from rest, no gravity: v = 2·t, power = 4·v = 8·t
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  RigidBody::Params bp;
  bp.mass.m = 2.0;
  auto& body = m.add<RigidBody>("body", bp);
  auto& push = m.add<WorldForce>(
      "push", WorldForce::Params{{TimeFunction::constant(4.0), TimeFunction(), TimeFunction()}});
  m.connect(body.frame_a, push.frame_b);
  const Dae dae = assemble(m);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.5, 0.1));
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_NEAR(tr("push.power", k), 8.0 * tr.t[k], 1e-8) << tr.t[k];
    EXPECT_NEAR(tr("body.E_kin", k), 4.0 * tr.t[k] * tr.t[k], 1e-8) << tr.t[k];  // ∫power dt
  }
}

}  // namespace
}  // namespace flexframe
