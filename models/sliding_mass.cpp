// models/sliding_mass.cpp — SlidingMass: a prismatic joint along world x with prescribed motion
// s(t) = A·sin(2π·f·t) carrying a mass. The drive force slider.f = m·s̈(t), and the world's cut
// force world.frame_b.f[1] = −m·s̈(t) (gravity acts along y, across the slide).
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "models/registry.hpp"

namespace flexframe {

ModelSpec sliding_mass_spec() {
  const SolverOptions o = rigid_model_defaults(0.5, 1e-3);
  return {"SlidingMass",
          "prismatic joint with prescribed 0.1·sin(2π·10·t) m carrying a mass",
          {{"A", 0.1, "m", "amplitude of the prescribed motion", ParamRange::between(-1e3, 1e3)},
           {"f", 10.0, "Hz", "frequency of the prescribed motion", ParamRange::between(0.0, 1e6)},
           {"m", 1.0, "kg", "sliding mass", ParamRange::between(1e-9, 1e6)}},
          o,
          [](Model& m, const ParamValues& p) {
            auto& world = m.add<World>("world");
            Prismatic::Params s;
            s.n = Vec3d(1.0, 0.0, 0.0);
            s.axis.motion = TimeFunction::sine(p("A"), p("f"));
            auto& slider = m.add<Prismatic>("slider", s);
            RigidBody::Params b;
            b.mass.m = p("m");
            b.mass.r_CM = Vec3d::Zero();
            b.mass.I = Mat3d::Identity() * 1e-3;
            auto& body = m.add<RigidBody>("body", b);
            m.connect(world.frame_b, slider.frame_a);
            m.connect(slider.frame_b, body.frame_a);
          }};
}

}  // namespace flexframe
