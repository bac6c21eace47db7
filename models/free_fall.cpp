// models/free_fall.cpp — FreeFall: a free rigid body (the root of its tree, six rigid states)
// thrown with initial velocity and spin under gravity.
//
// Closed form: r_0(t) = r0 + v0·t + ½·g·t²; angular momentum about the centre of mass, resolved
// in world, R_WF·I·w, is constant, and so is the rotational kinetic energy ½·wᵀ·I·w.
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "models/registry.hpp"

namespace flexframe {

ModelSpec free_fall_spec() {
  const ParamRange kVelocity = ParamRange::between(-1e4, 1e4),
                   kSpin = ParamRange::between(-1e4, 1e4);
  const SolverOptions o = rigid_model_defaults(2.0, 1e-2);
  return {"FreeFall",
          "free rigid body (its own root) with initial velocity and spin about all three axes",
          {{"m", 2.0, "kg", "mass", ParamRange::between(1e-9, 1e6)},
           {"Ixx", 0.1, "kg.m2", "principal moment about frame_a x (frame_a at the centre of mass)",
            ParamRange::positive(1e6)},
           {"Iyy", 0.2, "kg.m2", "principal moment about frame_a y", ParamRange::positive(1e6)},
           {"Izz", 0.25, "kg.m2", "principal moment about frame_a z", ParamRange::positive(1e6)},
           {"vx", 1.0, "m/s", "initial velocity, world x", kVelocity},
           {"vy", 5.0, "m/s", "initial velocity, world y (up)", kVelocity},
           {"vz", 0.0, "m/s", "initial velocity, world z", kVelocity},
           {"wx", 0.5, "rad/s", "initial spin about frame_a x", kSpin},
           {"wy", 4.0, "rad/s", "initial spin about frame_a y (the unstable middle axis)", kSpin},
           {"wz", 0.5, "rad/s", "initial spin about frame_a z", kSpin}},
          o,
          [](Model& m, const ParamValues& p) {
            // principal moments of a real body: each is at most the sum of the other two
            const double I[3] = {p("Ixx"), p("Iyy"), p("Izz")};
            const char* names[3] = {"Ixx", "Iyy", "Izz"};
            for (int k = 0; k < 3; ++k)
              if (I[k] > (I[(k + 1) % 3] + I[(k + 2) % 3]) * (1.0 + 1e-12))
                p.reject(names[k], std::string("must not exceed ") + names[(k + 1) % 3] + " + " +
                                       names[(k + 2) % 3] + " (a real body's principal moments)");
            m.add<World>("world");
            RigidBody::Params b;
            b.mass.m = p("m");
            b.mass.r_CM = Vec3d::Zero();
            b.mass.I = Vec3d(p("Ixx"), p("Iyy"), p("Izz")).asDiagonal();
            b.start.v_0 = Vec3d(p("vx"), p("vy"), p("vz"));
            b.start.w_a = Vec3d(p("wx"), p("wy"), p("wz"));
            m.add<RigidBody>("body", b);
          }};
}

}  // namespace flexframe
