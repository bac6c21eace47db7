// models/pendulum_chain.cpp — PendulumChain: n rigid links hinged end to end about z, each a
// BodyShape of length L with its mass at the far end; the first joint released at phi0, the
// others straight. Chaotic for n >= 2, so a test of conservation rather than of trajectories, and
// the model the benchmarks scale.
#include <cmath>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"
#include "models/registry.hpp"

namespace flexframe {

ModelSpec pendulum_chain_spec() {
  const SolverOptions o = rigid_model_defaults(5.0, 1e-2);
  return {"PendulumChain",
          "n rigid links hinged end to end about z (n = 2: double pendulum)",
          {{"n", 3.0, "1", "number of links", ParamRange::count(1, 10000)},
           {"L", 0.5, "m", "length of each link", ParamRange::between(1e-6, 1e3)},
           {"m", 1.0, "kg", "mass at the end of each link", ParamRange::between(1e-9, 1e6)},
           {"phi0", 60.0, "deg", "release angle of the first joint (the others start straight)",
            ParamRange::between(-360.0, 360.0)}},
          o,
          [](Model& model, const ParamValues& p) {
            const int n = p.count("n");
            const Frame* previous = &model.add<World>("world").frame_b;
            for (int i = 1; i <= n; ++i) {
              Revolute::Params rp;
              if (i == 1) rp.axis.start = p("phi0") * 3.14159265358979323846 / 180.0;
              auto& rev = model.add<Revolute>("rev" + std::to_string(i), rp);
              BodyShape::Params bp;
              bp.r_AB = Vec3d(0.0, -p("L"), 0.0);
              bp.mass.m = p("m");
              bp.mass.r_CM = bp.r_AB;
              bp.mass.I = Mat3d::Identity() * 1e-4;
              auto& link = model.add<BodyShape>("link" + std::to_string(i), bp);
              model.connect(*previous, rev.frame_a);
              model.connect(rev.frame_b, link.frame_a);
              previous = &link.frame_b;
            }
          }};
}

}  // namespace flexframe
