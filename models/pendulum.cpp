// models/pendulum.cpp — Pendulum and ReversedPendulum: a point mass on a massless rod, hinged
// about the world z axis, released from rest at rev.phi = phi0.
//
// Exact period: T = 4·sqrt(L/g)·K(sin(phi0/2)), K the complete elliptic integral of the first kind.
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "models/registry.hpp"

namespace flexframe {

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

std::vector<ParamSpec> pendulum_params() {
  return {{"phi0", 10.0, "deg", "release angle of rev.phi (from rest)",
           ParamRange::between(-360.0, 360.0)},
          {"L", 1.0, "m", "distance from the hinge to the mass (offset (0, -L, 0) at phi = 0)",
           ParamRange::between(1e-6, 1e3)},
          {"m", 1.0, "kg", "point mass", ParamRange::between(1e-9, 1e6)},
          {"d", 0.0, "N.m.s/rad", "viscous damping in the hinge", ParamRange::between(0.0, 1e6)}};
}

Revolute::Params hinge(const ParamValues& p) {
  Revolute::Params r;
  r.n = Vec3d(0.0, 0.0, 1.0);
  r.axis.start = p("phi0") * kDegree;
  r.axis.d = p("d");
  return r;
}

RigidBody::Params bob(const ParamValues& p) {
  RigidBody::Params b;
  b.mass.m = p("m");
  b.mass.r_CM = Vec3d(0.0, -p("L"), 0.0);
  b.mass.I = Mat3d::Zero();  // point mass
  return b;
}

SolverOptions pendulum_defaults() {
  return rigid_model_defaults(10.0, 1e-2);
}

}  // namespace

ModelSpec pendulum_spec() {
  return {"Pendulum", "point-mass pendulum on a revolute joint about z, released from rest",
          pendulum_params(), pendulum_defaults(), [](Model& m, const ParamValues& p) {
            auto& world = m.add<World>("world");
            auto& rev = m.add<Revolute>("rev", hinge(p));
            auto& body = m.add<RigidBody>("body", bob(p));
            m.connect(world.frame_b, rev.frame_a);
            m.connect(rev.frame_b, body.frame_a);
          }};
}

ModelSpec reversed_pendulum_spec() {
  return {"ReversedPendulum",
          "Pendulum with every connect reversed and the components added in reverse order",
          pendulum_params(), pendulum_defaults(), [](Model& m, const ParamValues& p) {
            auto& body = m.add<RigidBody>("body", bob(p));
            auto& rev = m.add<Revolute>("rev", hinge(p));
            auto& world = m.add<World>("world");
            m.connect(body.frame_a, rev.frame_b);
            m.connect(rev.frame_a, world.frame_b);
          }};
}

}  // namespace flexframe
