// models/stiff_beam_load.cpp — StiffBeamTipLoad: a massless StiffBeam with nothing but a load at
// its free end, the case that needs the flow rates (the massless form, docs/architecture.md
// stage 3): the tip follows the load at every instant, u_y = F(t)·L³/(3·E·I) on a clamp.
#include <cmath>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/stiff_beam.hpp"
#include "models/registry.hpp"

namespace flexframe {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<ParamSpec> tip_load_params() {
  return {
      {"L", 1.0, "m", "beam length", ParamRange::between(1e-6, 1e3)},
      {"h", 0.05, "m", "section height (along y)", ParamRange::between(1e-6, 10.0)},
      {"w", 0.05, "m", "section width (along z)", ParamRange::between(1e-6, 10.0)},
      {"E", 70e9, "Pa", "Young's modulus", ParamRange::between(1.0, 1e13)},
      {"G", 26e9, "Pa", "shear modulus", ParamRange::between(1.0, 1e13)},
      {"nelm", 5.0, "1", "number of beam elements (condensed onto the tip)",
       ParamRange::count(1, 1000)},
      {"alpha2", 0.0, "s", "stiffness-proportional damping C = alpha2*K; 0: none (q algebraic)",
       ParamRange::between(0.0, 1e3)},
      {"P", 1000.0, "N", "amplitude of the world force along y at the free end",
       ParamRange::between(-1e9, 1e9)},
      {"f", 5.0, "Hz", "frequency of the force, P*sin(2*pi*f*t); 0: the constant P",
       ParamRange::between(0.0, 1e4)},
      {"turn", 0.0, "rad", "amplitude of the support's rotation about z, turn*sin(2*pi*f_turn*t)",
       ParamRange::between(-10.0, 10.0)},
      {"f_turn", 2.0, "Hz", "frequency of the support's rotation", ParamRange::positive(1e4)},
      {"reversed", 0.0, "1", "1: the beam turned round, frame_b held and the load at frame_a",
       ParamRange::count(0, 1)}};
}

void build_tip_load(Model& m, const ParamValues& p) {
  m.add<World>("world", World::Params{Vec3d::Zero()});
  const bool reversed = p.count("reversed") == 1;
  // reversed, the beam runs from its loaded frame_a at x = L back to frame_b at the support
  auto& support = m.add<Fixed>(
      "support", Fixed::Params{Vec3d::Zero(),
                               reversed ? axis_rotation(Vec3d(0, 0, 1), kPi) : Mat3d::Identity()});
  StiffBeam::Params b;
  b.beam.L = p("L");
  b.beam.nelm = p.count("nelm");
  b.beam.E = p("E");
  b.beam.G = p("G");
  b.beam.section = CrossSection::rectangle(p("h"), p("w"));
  b.alpha2 = p("alpha2");
  auto& beam = m.add<StiffBeam>("beam", b);
  const TimeFunction F =
      p("f") > 0.0 ? TimeFunction::sine(p("P"), p("f")) : TimeFunction::constant(p("P"));
  auto& force = m.add<WorldForce>("force", WorldForce::Params{{TimeFunction(), F, TimeFunction()}});
  Revolute::Params turn;
  turn.axis.motion = TimeFunction::sine(p("turn"), p("f_turn"));
  auto& drive = m.add<Revolute>("drive", turn);
  m.connect(support.frame_b, drive.frame_a);
  m.connect(drive.frame_b, reversed ? beam.frame_b : beam.frame_a);
  m.connect(reversed ? beam.frame_a : beam.frame_b, force.frame_b);
}

}  // namespace

ModelSpec stiff_beam_tip_load_spec() {
  SolverOptions o;
  o.t_end = 0.5;
  o.dt_out = 1e-3;
  o.rtol = 1e-9;
  o.atol = 1e-11;
  return {"StiffBeamTipLoad",
          "a massless StiffBeam on a support turning by turn*sin(2*pi*f_turn*t) about z, with "
          "only a world force P*sin(2*pi*f*t) along y at its free end: the tip follows the "
          "load at every instant (u_y = F*L^3/(3*E*I) on a still support), its velocity and "
          "acceleration from the load's rates",
          tip_load_params(), o, build_tip_load};
}

}  // namespace flexframe
