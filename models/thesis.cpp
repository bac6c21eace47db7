// models/thesis.cpp — the thesis's test models (chapter 8) built on DynBeam: a 1 m aluminium
// beam, 50 mm × 50 mm, nelm = 5, clamped at frame_a, loads resolved in world at frame_b.
#include "components/dyn_beam.hpp"
#include "components/fixed.hpp"
#include "components/forces.hpp"
#include "models/registry.hpp"

namespace flexframe {

namespace {

std::vector<ParamSpec> beam_params() {
  return {{"L", 1.0, "m", "beam length"},
          {"h", 0.05, "m", "section height (along y)"},
          {"w", 0.05, "m", "section width (along z)"},
          {"E", 70e9, "Pa", "Young's modulus"},
          {"G", 26e9, "Pa", "shear modulus"},
          {"rho", 2700.0, "kg/m3", "density"},
          {"nelm", 5.0, "1", "number of beam elements"},
          {"zeta", 0.1, "1", "Rayleigh damping ratio at f1 and f2"},
          {"f1", 41.0, "Hz", "lower frequency of the Rayleigh fit"},
          {"f2", 1000.0, "Hz", "upper frequency of the Rayleigh fit"},
          {"scale", 1.0, "1", "factor on every load (for the proportionality tests)"}};
}

DynBeam::Params beam_from(const ParamValues& p) {
  DynBeam::Params b;
  b.beam.L = p("L");
  b.beam.nelm = static_cast<int>(p("nelm"));
  b.beam.E = p("E");
  b.beam.G = p("G");
  b.beam.rho = p("rho");
  b.beam.section = CrossSection::rectangle(p("h"), p("w"));
  b.damping = p("zeta") > 0.0 ? RayleighDamping::from_ratio(p("zeta"), p("f1"), p("f2"))
                              : RayleighDamping{};
  return b;
}

LoadFunctions constant(const Vec3d& v) {
  return {TimeFunction::constant(v(0)), TimeFunction::constant(v(1)), TimeFunction::constant(v(2))};
}

SolverOptions thesis_defaults() {
  SolverOptions o;
  o.t_end = 1.0;
  o.dt_out = 1e-3;
  o.rtol = 1e-7;
  o.atol = 1e-10;
  return o;
}

}  // namespace

ModelSpec force_xz_torque_xz_spec() {
  return {"ForceXZTorqueXZ",
          "thesis test 1: clamped beam, 1000 N and 1000 N·m along world x and z at frame_b, no "
          "gravity",
          beam_params(), thesis_defaults(), [](Model& m, const ParamValues& p) {
            m.add<World>("world", World::Params{Vec3d::Zero()});
            auto& clamp = m.add<Fixed>("clamp");
            auto& beam = m.add<DynBeam>("beam", beam_from(p));
            const double s = p("scale");
            auto& force =
                m.add<WorldForce>("force", WorldForce::Params{constant(Vec3d(1000, 0, 1000) * s)});
            auto& torque = m.add<WorldTorque>(
                "torque", WorldTorque::Params{constant(Vec3d(1000, 0, 1000) * s)});
            m.connect(clamp.frame_b, beam.frame_a);
            m.connect(beam.frame_b, force.frame_b);
            m.connect(beam.frame_b, torque.frame_b);
          }};
}

}  // namespace flexframe
