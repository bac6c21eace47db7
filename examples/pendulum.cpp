// examples/pendulum.cpp — the README's example, compiled and run by the tests so it cannot rot.
#include <cstdio>
#include <flexframe/components/fixed.hpp>
#include <flexframe/components/revolute.hpp>
#include <flexframe/components/rigid_body.hpp>
#include <flexframe/core/assembler.hpp>
#include <flexframe/solver/ida_solver.hpp>

using namespace flexframe;

int main() {
  Model m;
  auto& world = m.add<World>("world");  // gravity (0, -9.81, 0) m/s²
  Revolute::Params hinge;
  hinge.n = Vec3d(0, 0, 1);  // axis in frame_a
  hinge.axis.start = 0.5;    // rev.phi at t = 0 [rad]
  auto& rev = m.add<Revolute>("rev", hinge);
  RigidBody::Params bob;
  bob.mass.m = 1.0;                 // [kg]
  bob.mass.r_CM = Vec3d(0, -1, 0);  // [m], in frame_a
  bob.mass.I = Mat3d::Zero();       // point mass
  auto& body = m.add<RigidBody>("body", bob);
  m.connect(world.frame_b, rev.frame_a);
  m.connect(rev.frame_b, body.frame_a);

  Dae dae = assemble(m, "pendulum");  // throws ModelError naming what is wrong
  SolverOptions o;
  o.t_end = 5.0;
  o.dt_out = 0.5;
  const int phi = dae.find("rev.phi");
  simulate(dae, o,
           [&](double t, const double* y, const double*) { std::printf("%g %g\n", t, y[phi]); });
}
