// models/spin_up.cpp — SpinUpBeam: a clamped beam on a hub spun up about z (Kane, Ryan and
// Banerjee 1987, "Dynamics of a cantilever beam attached to a moving base"), the classic test of
// geometric stiffening: without it, linear FFRF softens the in-plane bending mode as ω0² − Ω² and
// diverges once Ω passes ω0 (2.91 rad/s for the default beam; the default spins to 6 rad/s).
//
// Components: world (no gravity), hub (Revolute about world z, angle TimeFunction::spin_up(Ω, T)),
// the beam along the hub's x, clamped to hub.frame_b: one DynBeam "beam" for segments = 1, else a
// chain beam1 … beamk of DynBeams of L/k each (until DynBeam has a `segments` option of its own,
// the chain stands for it), each of nelm elements. The tip deflection in the hub frame is
// beam.u_b (segments = 1), or T_hub·(r_0(beamk.frame_b) − r_0(hub.frame_b)) − (L, 0, 0).
#include <algorithm>
#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/revolute.hpp"
#include "models/registry.hpp"

namespace flexframe {

namespace {

// Kane, Ryan and Banerjee's beam: A = 7.2968e-5 m², I = 8.2189e-9 m⁴ (bending in the plane of
// rotation, about z). A rectangle with h along y has A = w·h and I_z = w·h³/12 = A·h²/12, so
// h = √(12·I/A) = 36.8 mm and w = A/h = 1.98 mm.
constexpr double kKaneA = 7.2968e-5, kKaneI = 8.2189e-9;
const double kKaneH = std::sqrt(12.0 * kKaneI / kKaneA);
const double kKaneW = kKaneA / kKaneH;

// β1·L of the first clamped-free bending mode: cos(βL)·cosh(βL) = −1
constexpr double kPi = 3.14159265358979323846;
constexpr double kBeta1L = 1.875104068711961;

void build_spin_up(Model& m, const ParamValues& p) {
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  Revolute::Params hp;
  hp.n = Vec3d(0, 0, 1);
  hp.axis.motion = TimeFunction::spin_up(p("Omega"), p("T"));
  auto& hub = m.add<Revolute>("hub", hp);
  m.connect(world.frame_b, hub.frame_a);

  const int k = p.count("segments");
  DynBeam::Params b;
  b.beam.L = p("L") / k;
  b.beam.nelm = p.count("nelm");
  const ModalChoice modal = modal_choice(p);
  b.modes = modal.modes;
  b.f_max = modal.f_max;
  b.mode_tol = modal.mode_tol;
  b.quasi_static = modal.quasi_static;
  b.beam.E = p("E");
  b.beam.G = p("G");
  b.beam.rho = p("rho");
  b.beam.section = CrossSection::rectangle(p("h"), p("w"));
  // Kelvin–Voigt (strain-rate) damping C = α2·K: ζ at the first clamped bending frequency of the
  // whole beam, ω1 = (β1·L)²·√(EI_z/(ρA·L⁴)), so that cutting the beam does not change it
  const double L = p("L"), EI = p("E") * b.beam.section.I_z, rhoA = p("rho") * b.beam.section.A;
  const double w1 = kBeta1L * kBeta1L * std::sqrt(EI / (rhoA * L * L * L * L));
  if (p.count("material_damping") == 1) {
    b.damping = RayleighDamping{0.0, 2.0 * p("zeta") / w1};
  } else {  // the thesis's Rayleigh fit, ζ at the first bending and first torsion modes (the
    // torsion mode of a slender beam lies far above; the max only keeps f2 > f1 for any input)
    const CrossSection& c = b.beam.section;
    const double wt = kPi / (2.0 * L) * std::sqrt(p("G") * c.K_v / (p("rho") * (c.I_y + c.I_z)));
    b.damping =
        RayleighDamping::from_ratio(p("zeta"), w1 / (2 * kPi), std::max(wt, 2 * w1) / (2 * kPi));
  }
  b.stiffening = p.count("stiffening") == 1;
  const Frame* previous = &hub.frame_b;
  for (int i = 1; i <= k; ++i) {
    auto& beam = m.add<DynBeam>(k == 1 ? std::string("beam") : "beam" + std::to_string(i), b);
    m.connect(*previous, beam.frame_a);
    previous = &beam.frame_b;
  }
}

}  // namespace

ModelSpec spin_up_spec() {
  // Kane's case needs t_end past T = 15 s; rtol 1e-6 resolves the slow in-plane motion (periods
  // of seconds) to far better than the 5 % the comparisons ask for (tests/models/spin_up_test.cpp)
  SolverOptions o;
  o.t_end = 20.0;
  o.dt_out = 0.05;
  o.rtol = 1e-6;
  o.atol = 1e-8;
  ModelSpec spec{
      "SpinUpBeam",
      "a clamped beam on a hub spun up about z to Omega over T (Kane, Ryan and Banerjee "
      "1987), with or without geometric stiffening; a chain of `segments` beams",
      {{"Omega", 6.0, "rad/s", "final spin rate of the hub", ParamRange::between(-1e4, 1e4)},
       {"T", 15.0, "s", "duration of the spin-up", ParamRange::positive(1e6)},
       {"L", 8.0, "m", "beam length", ParamRange::between(1e-6, 1e3)},
       {"h", kKaneH, "m", "section height (along y, in the plane of rotation)",
        ParamRange::between(1e-6, 10.0)},
       {"w", kKaneW, "m", "section width (along z)", ParamRange::between(1e-6, 10.0)},
       {"E", 6.8952e10, "Pa", "Young's modulus", ParamRange::between(1.0, 1e13)},
       {"G", 2.652e10, "Pa", "shear modulus (E/2.6, ν = 0.3)", ParamRange::between(1.0, 1e13)},
       {"rho", 2766.7, "kg/m3", "density", ParamRange::between(1e-3, 1e5)},
       {"nelm", 10.0, "1", "beam elements per segment", ParamRange::count(1, 1000)},
       {"segments", 1.0, "1", "beams in the chain (1: one beam named beam)",
        ParamRange::count(1, 1000)},
       {"material_damping", 1.0, "1",
        "1: strain-rate damping C = a2*K, zeta at the first bending mode (a material "
        "property); 0: the thesis's Rayleigh fit relative to frame_a, zeta at the first "
        "bending and first torsion modes",
        ParamRange::count(0, 1)},
       {"stiffening", 1.0, "1", "geometric stiffening of each beam (1) or not (0)",
        ParamRange::count(0, 1)},
       // Kane's beam is undamped. 0.5 % at the first mode lets transients decay (over
       // 1/(ζ·ω1) ≈ 70 s) without changing the quasi-static lag of the smooth spin-up, and
       // damps the axial and higher bending modes (ζ_i = ζ·ω_i/ω1) that BDF need not resolve
       {"zeta", 0.005, "1",
        "damping ratio at the first bending mode (and first torsion, material_damping = 0)",
        ParamRange::between(0.0, 10.0)}},
      o,
      build_spin_up};
  for (ParamSpec& m : modal_param_specs()) spec.params.push_back(std::move(m));
  return spec;
}

}  // namespace flexframe
