// models/thesis.cpp — the thesis's test models (chapter 8) built on DynBeam: a 1 m aluminium
// beam, 50 mm × 50 mm, nelm = 5, clamped at frame_a, loads resolved in world at frame_b; their
// Reversed variants (every connect reversed, components added in reverse order), the Flipped
// ones (the beam turned round), the free beam, chains of beams, and EndMomentBeam (a quarter
// circle: large rotation through `segments`).
#include <cmath>
#include <functional>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"
#include "models/registry.hpp"

namespace flexframe {

std::vector<ParamSpec> beam_params(bool modern) {
  const bool material_damping = modern;
  std::vector<ParamSpec> params = {
      {"L", 1.0, "m", "beam length", ParamRange::between(1e-6, 1e3)},
      {"h", 0.05, "m", "section height (along y)", ParamRange::between(1e-6, 10.0)},
      {"w", 0.05, "m", "section width (along z)", ParamRange::between(1e-6, 10.0)},
      {"E", 70e9, "Pa", "Young's modulus", ParamRange::between(1.0, 1e13)},
      {"G", 26e9, "Pa", "shear modulus", ParamRange::between(1.0, 1e13)},
      {"rho", 2700.0, "kg/m3", "density", ParamRange::between(1e-3, 1e5)},
      {"nelm", 5.0, "1", "number of beam elements (per segment)", ParamRange::count(1, 1000)},
      {"segments", 1.0, "1",
       "FFRF sub-beams of L/segments in a chain, for large rotations (each keeps |θ| < 0.1 rad)",
       ParamRange::count(1, 1000)},
      {"material_damping", material_damping ? 1.0 : 0.0, "1",
       "1: strain-rate damping C = a2*K, zeta at f1 (a material property); 0: the thesis's "
       "Rayleigh C = a1*m_ff + a2*K relative to frame_a, zeta at f1 and f2",
       ParamRange::count(0, 1)},
      {"exact_port", modern ? 1.0 : 0.0, "1",
       "1: frame_b's torque enters as H(theta)^T*t_b, exact power; 0: as T_rel^T*t_b, the "
       "thesis's (42), linear statics for loads fixed in frame_a",
       ParamRange::count(0, 1)},
      // The thesis does not state its damping. One Rayleigh setting, ζ at the first bending
      // (41.13 Hz) and first torsion (712.8 Hz) modes of the clamped beam, was calibrated so
      // that ForceXZTorqueXZ's u_y(0.012 s) equals Dymola's 21.8086e-3 m (bisection on ζ at
      // rtol 1e-9; tests/models/thesis_report_test.cpp checks it). It is used unchanged in
      // every model: the other first amplitudes are predictions. The material damping takes
      // the same ζ at the first bending mode.
      {"zeta", 0.11771, "1", "damping ratio at f1 (and f2 when material_damping = 0); 0: none",
       ParamRange::between(0.0, 10.0)},
      {"f1", 41.13, "Hz", "frequency where the damping ratio is zeta (first bending mode)",
       ParamRange::positive(1e9)},
      {"f2", 712.8, "Hz",
       "second frequency of the Rayleigh fit, > f1 (first torsion mode; material_damping = 0 "
       "only)",
       ParamRange::positive(1e9)},
      {"scale", 1.0, "1", "factor on every load (for the proportionality tests)",
       ParamRange::between(-1e3, 1e3)}};
  // after the beam's own: the modal choice
  for (ParamSpec& m : modal_param_specs()) params.push_back(std::move(m));
  return params;
}

DynBeam::Params beam_from(const ParamValues& p, double length_factor, int nelm) {
  DynBeam::Params b;
  b.beam.L = p("L") * length_factor;
  b.beam.nelm = nelm > 0 ? nelm : p.count("nelm");
  b.segments = p.count("segments");
  const ModalChoice modal = modal_choice(p);
  b.modes = modal.modes;
  b.f_max = modal.f_max;
  b.mode_tol = modal.mode_tol;
  b.quasi_static = modal.quasi_static;
  b.beam.E = p("E");
  b.beam.G = p("G");
  b.beam.rho = p("rho");
  b.beam.section = CrossSection::rectangle(p("h"), p("w"));
  b.exact_torque_port = p.count("exact_port") == 1;
  b.damping = beam_damping(p);
  return b;
}

RayleighDamping beam_damping(const ParamValues& p) {
  if (p.count("material_damping") == 1) return RayleighDamping::material(p("zeta"), p("f1"));
  if (!(p("f2") > p("f1")))
    p.reject("f2", "must be greater than f1 = " + exact_text(p("f1")) + " Hz");
  return RayleighDamping::from_ratio(p("zeta"), p("f1"), p("f2"));
}

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The beam models' parameters. `modern` chooses the defaults of `material_damping` and
/// `exact_port`: 0 (the thesis's Rayleigh damping relative to frame_a and its torque port (42),
/// which reproduce its linear Dymola and Abaqus tables) for the seven thesis tests and their
/// Reversed variants, 1 (strain-rate damping, a property of the material, and the exact-power
/// torque port) for every other beam model.
LoadFunctions constant(const Vec3d& v) {
  return {TimeFunction::constant(v(0)), TimeFunction::constant(v(1)), TimeFunction::constant(v(2))};
}

SolverOptions thesis_defaults(double t_end = 1.0) {
  SolverOptions o;
  o.t_end = t_end;
  o.dt_out = 1e-3;
  o.rtol = 1e-7;
  o.atol = 1e-10;
  return o;
}

/// Adds components in the given or the reverse order, and connects in the given or the reverse
/// direction and order: the same model either way.
class Builder {
 public:
  Builder(Model& m, bool reversed) : m_(m), reversed_(reversed) {}
  void add(std::function<void()> f) { adds_.push_back(std::move(f)); }
  void connect(const Frame* const* a, const Frame* const* b) { connects_.emplace_back(a, b); }
  void build() {
    if (reversed_) {
      for (auto it = adds_.rbegin(); it != adds_.rend(); ++it) (*it)();
      for (auto it = connects_.rbegin(); it != connects_.rend(); ++it)
        m_.connect(**it->second, **it->first);
    } else {
      for (auto& f : adds_) f();
      for (auto& [a, b] : connects_) m_.connect(**a, **b);
    }
  }

 private:
  Model& m_;
  bool reversed_;
  std::vector<std::function<void()>> adds_;
  std::vector<std::pair<const Frame* const*, const Frame* const*>> connects_;
};

/// A clamped beam loaded at its free end (thesis tests 1, 2 and the reaction tests).
struct LoadCase {
  Vec3d force, torque;
  bool gravity;
};

void build_loaded(Model& m, const ParamValues& p, const LoadCase& c, bool reversed) {
  const double s = p("scale");
  const Frame *world_b = nullptr, *clamp_b = nullptr, *beam_a = nullptr, *beam_b = nullptr,
              *force_b = nullptr, *torque_b = nullptr;
  Builder b(m, reversed);
  b.add([&] {
    world_b = &m.add<World>("world", World::Params{c.gravity ? Vec3d(0, -9.81, 0) : Vec3d::Zero()})
                   .frame_b;
  });
  b.add([&] { clamp_b = &m.add<Fixed>("clamp").frame_b; });
  b.add([&] {
    auto& beam = m.add<DynBeam>("beam", beam_from(p));
    beam_a = &beam.frame_a;
    beam_b = &beam.frame_b;
  });
  b.add([&] {
    force_b = &m.add<WorldForce>("force", WorldForce::Params{constant(c.force * s)}).frame_b;
  });
  b.add([&] {
    torque_b = &m.add<WorldTorque>("torque", WorldTorque::Params{constant(c.torque * s)}).frame_b;
  });
  b.connect(&clamp_b, &beam_a);
  b.connect(&beam_b, &force_b);
  b.connect(&beam_b, &torque_b);
  b.build();
  (void)world_b;
}

/// The prescribed-translation tests: a prismatic joint drives frame_a with 0.1·sin(2π·10·t) m.
void build_translation(Model& m, const ParamValues& p, const Vec3d& axis, bool reversed) {
  const Frame *world_b = nullptr, *slider_a = nullptr, *slider_b = nullptr, *beam_a = nullptr;
  Builder b(m, reversed);
  b.add([&] { world_b = &m.add<World>("world", World::Params{Vec3d::Zero()}).frame_b; });
  b.add([&] {
    Prismatic::Params sp;
    sp.n = axis;
    sp.axis.motion = TimeFunction::sine(0.1 * p("scale"), 10.0);
    auto& slider = m.add<Prismatic>("slider", sp);
    slider_a = &slider.frame_a;
    slider_b = &slider.frame_b;
  });
  b.add([&] { beam_a = &m.add<DynBeam>("beam", beam_from(p)).frame_a; });
  b.connect(&world_b, &slider_a);
  b.connect(&slider_b, &beam_a);
  b.build();
}

ModelSpec loaded_spec(const std::string& name, const std::string& what, const LoadCase& c,
                      bool reversed) {
  return {name + (reversed ? "Reversed" : ""),
          what + (reversed ? " (every connect reversed, components in reverse order)" : ""),
          beam_params(false), thesis_defaults(),
          [c, reversed](Model& m, const ParamValues& p) { build_loaded(m, p, c, reversed); }};
}

ModelSpec translation_spec(const std::string& name, const Vec3d& axis, bool reversed) {
  return {name + (reversed ? "Reversed" : ""),
          "prismatic joint drives frame_a with 0.1·sin(2π·10·t) m along world " +
              name.substr(name.size() - 1) + (reversed ? " (reversed connects)" : ""),
          beam_params(false), thesis_defaults(), [axis, reversed](Model& m, const ParamValues& p) {
            build_translation(m, p, axis, reversed);
          }};
}

const LoadCase kForceXZTorqueXZ{Vec3d(1000, 0, 1000), Vec3d(1000, 0, 1000), false};
const LoadCase kForceYGTorqueY{Vec3d(0, 1000, 0), Vec3d(0, 1000, 0), true};
const LoadCase kReactionForces{Vec3d(1000, 1000, 1000), Vec3d::Zero(), false};
const LoadCase kReactionTorques{Vec3d::Zero(), Vec3d(1000, 1000, 1000), false};

/// frame_b held: the beam's x axis points along −x of world, so frame_a sits at (L, 0, 0).
const Mat3d kTurned = axis_rotation(Vec3d(0, 0, 1), kPi);

}  // namespace

std::vector<ModelSpec> thesis_specs() {
  std::vector<ModelSpec> s;
  for (bool reversed : {false, true}) {
    s.push_back(loaded_spec("ForceXZTorqueXZ",
                            "thesis test 1: clamped beam, 1000 N and 1000 N·m along world x and z "
                            "at frame_b, no gravity",
                            kForceXZTorqueXZ, reversed));
    s.push_back(loaded_spec("ForceYGTorqueY",
                            "thesis test 2: 1000 N and 1000 N·m along world y at frame_b, gravity "
                            "along −y",
                            kForceYGTorqueY, reversed));
    s.push_back(translation_spec("TranslationX", Vec3d(1, 0, 0), reversed));
    s.push_back(translation_spec("TranslationY", Vec3d(0, 1, 0), reversed));
    s.push_back(translation_spec("TranslationZ", Vec3d(0, 0, 1), reversed));
    s.push_back(loaded_spec("ReactionForces", "1000 N along world x, y and z at frame_b",
                            kReactionForces, reversed));
    s.push_back(loaded_spec("ReactionTorques", "1000 N·m about world x, y and z at frame_b",
                            kReactionTorques, reversed));
  }

  s.push_back({"ForceXZTorqueXZFlipped",
               "ForceXZTorqueXZ with the beam turned round: frame_b clamped at the origin, the "
               "loads at frame_a at x = L",
               beam_params(true), thesis_defaults(), [](Model& m, const ParamValues& p) {
                 m.add<World>("world", World::Params{Vec3d::Zero()});
                 auto& clamp = m.add<Fixed>("clamp", Fixed::Params{Vec3d::Zero(), kTurned});
                 auto& beam = m.add<DynBeam>("beam", beam_from(p));
                 const double sc = p("scale");
                 auto& force = m.add<WorldForce>(
                     "force", WorldForce::Params{constant(kForceXZTorqueXZ.force * sc)});
                 auto& torque = m.add<WorldTorque>(
                     "torque", WorldTorque::Params{constant(kForceXZTorqueXZ.torque * sc)});
                 m.connect(clamp.frame_b, beam.frame_b);
                 m.connect(beam.frame_a, force.frame_b);
                 m.connect(beam.frame_a, torque.frame_b);
               }});

  s.push_back({"TranslationYFlipped",
               "TranslationY with the prismatic joint driving frame_b; frame_a is free",
               beam_params(true), thesis_defaults(), [](Model& m, const ParamValues& p) {
                 auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
                 Prismatic::Params sp;
                 sp.n = Vec3d(0, 1, 0);
                 sp.axis.motion = TimeFunction::sine(0.1 * p("scale"), 10.0);
                 auto& slider = m.add<Prismatic>("slider", sp);
                 auto& beam = m.add<DynBeam>("beam", beam_from(p));
                 m.connect(world.frame_b, slider.frame_a);
                 m.connect(slider.frame_b, beam.frame_b);  // the beam extends along −x
               }});

  {
    auto params = beam_params(true);
    for (auto& q : params) {
      if (q.name == "zeta") q.value = 0.0;  // undamped: energy must be conserved
      // every stiff mode is undamped and must be followed: two elements keep a 1 s run short
      if (q.name == "nelm") q.value = 2.0;
    }
    params.push_back({"spin", 2.0, "rad/s", "initial angular velocity about frame_a's y axis",
                      ParamRange::between(-1e4, 1e4)});
    params.push_back({"bend", 1e-3, "m", "initial tip deflection along y (a quadratic shape)",
                      ParamRange::between(-10.0, 10.0)});
    SolverOptions o = thesis_defaults(1.0);
    s.push_back({"FreeBeam",
                 "an unsupported, undamped beam (a root with six rigid states), started bent "
                 "and spinning; loads at frame_a and frame_b scaled by `scale` (0 by default)",
                 params, o, [](Model& m, const ParamValues& p) {
                   m.add<World>("world", World::Params{Vec3d::Zero()});
                   DynBeam::Params bp = beam_from(p);
                   const int n = 6 * bp.beam.nelm;
                   bp.q_start = Eigen::VectorXd::Zero(n * bp.segments);
                   // each segment in its own tangent frame: the shape less its value and slope
                   // at the segment's start, which for these shapes is the same shape in x − x_0
                   const double L = bp.beam.L, l = L / bp.segments;
                   for (int seg = 0; seg < bp.segments; ++seg)
                     for (int node = 1; node <= bp.beam.nelm; ++node) {
                       const double x = l * node / bp.beam.nelm;
                       const int k = n * seg + 6 * (node - 1);
                       bp.q_start(k + 1) = p("bend") * x * x / (L * L);  // v
                       bp.q_start(k + 5) = p("bend") * 2 * x / (L * L);  // θz = v'
                       bp.q_start(k + 3) = 0.5 * p("bend") * x / L;      // θx
                     }
                   bp.start.w_a = Vec3d(0.3, p("spin"), 0.5);
                   bp.start.v_0 = Vec3d(0.1, 0.0, -0.2);
                   auto& beam = m.add<DynBeam>("beam", bp);
                   const double sc = p("scale");
                   auto& fa = m.add<WorldForce>("load_a",
                                                WorldForce::Params{constant(Vec3d(0, 10, 0) * sc)});
                   auto& fb = m.add<WorldForce>(
                       "load_b", WorldForce::Params{constant(Vec3d(0, -10, 0) * sc)});
                   m.connect(beam.frame_a, fa.frame_b);
                   m.connect(beam.frame_b, fb.frame_b);
                 }});
    for (auto& q : s.back().params)
      if (q.name == "scale") q.value = 0.0;
  }

  {
    auto params = beam_params(true);
    params.push_back({"k", 3.0, "1", "number of beams in the chain", ParamRange::count(1, 1000)});
    s.push_back({"BeamChain",
                 "k clamped beams of nelm elements each, end to end (total length L), "
                 "ForceXZTorqueXZ loads at the end",
                 params, thesis_defaults(), [](Model& m, const ParamValues& p) {
                   const int k = p.count("k");
                   m.add<World>("world", World::Params{Vec3d::Zero()});
                   const Frame* previous = &m.add<Fixed>("clamp").frame_b;
                   for (int i = 1; i <= k; ++i) {
                     auto& beam = m.add<DynBeam>("beam" + std::to_string(i), beam_from(p, 1.0 / k));
                     m.connect(*previous, beam.frame_a);
                     previous = &beam.frame_b;
                   }
                   const double sc = p("scale");
                   auto& force = m.add<WorldForce>(
                       "force", WorldForce::Params{constant(kForceXZTorqueXZ.force * sc)});
                   auto& torque = m.add<WorldTorque>(
                       "torque", WorldTorque::Params{constant(kForceXZTorqueXZ.torque * sc)});
                   m.connect(*previous, force.frame_b);
                   m.connect(*previous, torque.frame_b);
                 }});
    for (auto& q : s.back().params)
      if (q.name == "nelm") q.value = 5.0;
  }

  {
    auto params = beam_params(true);
    for (auto& q : params)
      if (q.name == "nelm") q.value = 15.0;
    s.push_back({"Beam15", "one clamped beam of 15 elements with the ForceXZTorqueXZ loads", params,
                 thesis_defaults(), [](Model& m, const ParamValues& p) {
                   build_loaded(m, p, kForceXZTorqueXZ, false);
                 }});
  }

  s.push_back({"TwoBeamsAndBody",
               "the thesis's crash case: beam, rigid body, beam, clamped, under gravity and a "
               "tip load",
               beam_params(true), thesis_defaults(), [](Model& m, const ParamValues& p) {
                 m.add<World>("world");
                 auto& clamp = m.add<Fixed>("clamp");
                 auto& beam1 = m.add<DynBeam>("beam1", beam_from(p, 0.5));
                 BodyShape::Params bs;
                 bs.r_AB = Vec3d(0.1, 0, 0);
                 bs.mass.m = 2.0;
                 bs.mass.r_CM = Vec3d(0.05, 0, 0);
                 bs.mass.I = Mat3d::Identity() * 2e-3;
                 auto& body = m.add<BodyShape>("body", bs);
                 auto& beam2 = m.add<DynBeam>("beam2", beam_from(p, 0.5));
                 auto& force = m.add<WorldForce>(
                     "force", WorldForce::Params{constant(Vec3d(0, -500, 300) * p("scale"))});
                 m.connect(clamp.frame_b, beam1.frame_a);
                 m.connect(beam1.frame_b, body.frame_a);
                 m.connect(body.frame_b, beam2.frame_a);
                 m.connect(beam2.frame_b, force.frame_b);
               }});
  return s;
}

ModelSpec end_moment_beam_spec() {
  return {"EndMomentBeam",
          "the thesis beam clamped at frame_a, a constant world torque (π/2)·E·I_z/L about z at "
          "frame_b, no gravity: it bends into a quarter circle (tip (2L/π, 2L/π), rotation π/2); "
          "segments = 1 shows the linear beam's limit",
          beam_params(true), thesis_defaults(0.1), [](Model& m, const ParamValues& p) {
            m.add<World>("world", World::Params{Vec3d::Zero()});
            auto& clamp = m.add<Fixed>("clamp");
            const DynBeam::Params bp = beam_from(p);
            auto& beam = m.add<DynBeam>("beam", bp);
            // M·L/(E·I_z) = π/2: uniform curvature 1/R = M/(E·I_z) = π/(2L)
            const double M = kPi / 2 * bp.beam.E * bp.beam.section.I_z / bp.beam.L * p("scale");
            auto& torque =
                m.add<WorldTorque>("torque", WorldTorque::Params{constant(Vec3d(0, 0, M))});
            m.connect(clamp.frame_b, beam.frame_a);
            m.connect(beam.frame_b, torque.frame_b);
          }};
}

}  // namespace flexframe
