// models/loops.cpp — models with closed kinematic loops (the assembler's close_loops stage,
// core/loop_closure.cpp):
//   ClampedClampedBeam     a beam clamped at both ends, loaded at mid-span (two halves meet there)
//   BeamPrescribedBothEnds the thesis's table 1, first row: both frames driven by prismatics
//   RigidFourBar           four rigid links (the ground one included) on revolutes, gravity
//   FlexibleSliderCrank    a rigid crank at constant speed, a DynBeam connecting rod, a slider
// and Reversed variants of the first and third (every component turned end for end).
#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"
#include "models/registry.hpp"

namespace flexframe {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

/// The beam turned round about z: its x axis along −x of world.
const Mat3d kTurned = axis_rotation(Vec3d(0, 0, 1), kPi);

/// A model's default solver options.
SolverOptions defaults(double t_end, double dt_out, double rtol, double atol) {
  SolverOptions o;
  o.t_end = t_end;
  o.dt_out = dt_out;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

// ---- ClampedClampedBeam

std::vector<ParamSpec> clamped_params() {
  std::vector<ParamSpec> p = beam_params(true);
  for (ParamSpec& s : p)
    if (s.name == "nelm") {
      s.value = 10.0;
      s.doc = "number of beam elements, even: nelm/2 in each half (mid-span is a node)";
      s.range = ParamRange::count(2, 1000);
    }
  p.push_back({"P", 1000.0, "N", "load at mid-span, along −y of world (scaled by `scale`)",
               ParamRange::between(-1e9, 1e9)});
  p.push_back({"g", 0.0, "m/s2", "gravity along −y of world", ParamRange::between(0.0, 100.0)});
  return p;
}

void build_clamped(Model& m, const ParamValues& p, bool reversed) {
  const int nelm = p.count("nelm");
  if (nelm % 2 != 0) p.reject("nelm", "must be even (mid-span is the node where the halves meet)");
  const double L = p("L");
  const DynBeam::Params half = beam_from(p, 0.5, nelm / 2);
  m.add<World>("world", World::Params{Vec3d(0.0, 0.0 - p("g"), 0.0)});
  // reversed, the beams' x axes point along −x of world: so do the clamps' frames
  auto& left =
      m.add<Fixed>("left", Fixed::Params{Vec3d::Zero(), reversed ? kTurned : Mat3d::Identity()});
  auto& right =
      m.add<Fixed>("right", Fixed::Params{Vec3d(L, 0, 0), reversed ? kTurned : Mat3d::Identity()});
  auto& half1 = m.add<DynBeam>("half1", half);
  auto& half2 = m.add<DynBeam>("half2", half);
  auto& load = m.add<WorldForce>(
      "load",
      WorldForce::Params{{TimeFunction::constant(0.0), TimeFunction::constant(-p("P") * p("scale")),
                          TimeFunction::constant(0.0)}});
  if (!reversed) {  // left → half1 → mid → half2 → right
    m.connect(left.frame_b, half1.frame_a);
    m.connect(half1.frame_b, half2.frame_a);
    m.connect(half2.frame_b, right.frame_b);
    m.connect(half1.frame_b, load.frame_b);
  } else {  // every beam turned round: right → half2 → mid → half1 → left
    m.connect(right.frame_b, half2.frame_a);
    m.connect(half2.frame_b, half1.frame_a);
    m.connect(half1.frame_b, left.frame_b);
    m.connect(half2.frame_b, load.frame_b);
  }
}

ModelSpec clamped_spec(bool reversed) {
  const SolverOptions o = defaults(0.1, 1e-4, 1e-7, 1e-10);
  return {reversed ? "ClampedClampedBeamReversed" : "ClampedClampedBeam",
          std::string("a beam clamped at both ends (x = 0 and x = L) under a load P at mid-span, "
                      "where its two halves meet; static deflection P·L³/(192·E·I)") +
              (reversed ? " (both halves turned round: frame_a at the right)" : ""),
          clamped_params(), o,
          [reversed](Model& m, const ParamValues& p) { build_clamped(m, p, reversed); }};
}

// ---- BeamPrescribedBothEnds

std::vector<ParamSpec> both_ends_params() {
  std::vector<ParamSpec> p = beam_params(true);
  p.push_back({"A_a", 0.1, "m", "amplitude of frame_a's motion along y, A_a·sin(2π·f·t)",
               ParamRange::between(-10.0, 10.0)});
  p.push_back({"A_b", 0.1, "m",
               "amplitude of frame_b's motion along y (A_b = A_a: a rigid "
               "translation)",
               ParamRange::between(-10.0, 10.0)});
  p.push_back({"f", 10.0, "Hz", "frequency of both motions", ParamRange::positive(1e4)});
  p.push_back({"uniform", 0.0, "1",
               "1: both frames move at the constant velocity 2π·f·A (the sine's at t = 0) "
               "instead of the sine: no inertia load, so A_a = A_b is a rigid translation",
               ParamRange::count(0, 1)});
  return p;
}

ModelSpec both_ends_spec() {
  const SolverOptions o = defaults(0.5, 1e-3, 1e-7, 1e-10);
  return {"BeamPrescribedBothEnds",
          "thesis table 1, first row: the beam's frame_a and frame_b each driven along y by a "
          "prismatic joint, A_a·sin(2π·f·t) and A_b·sin(2π·f·t), no gravity (the same sine "
          "at both ends still bends the beam by its inertia, ρ·A·ÿ between two clamps)",
          both_ends_params(), o, [](Model& m, const ParamValues& p) {
            m.add<World>("world", World::Params{Vec3d::Zero()});
            auto& ground_b =
                m.add<Fixed>("ground_b", Fixed::Params{Vec3d(p("L"), 0, 0), Mat3d::Identity()});
            auto& world = static_cast<World&>(*m.find("world"));
            Prismatic::Params pa, pb;
            pa.n = pb.n = Vec3d(0, 1, 0);
            const double span = 1e9;  // a constant velocity: a ramp that ends after any run
            const double w = 2 * kPi * p("f");
            pa.axis.motion = p.count("uniform") ? TimeFunction::ramp(w * p("A_a") * span, span)
                                                : TimeFunction::sine(p("A_a"), p("f"));
            pb.axis.motion = p.count("uniform") ? TimeFunction::ramp(w * p("A_b") * span, span)
                                                : TimeFunction::sine(p("A_b"), p("f"));
            auto& drive_a = m.add<Prismatic>("drive_a", pa);
            auto& drive_b = m.add<Prismatic>("drive_b", pb);
            auto& beam = m.add<DynBeam>("beam", beam_from(p));
            m.connect(world.frame_b, drive_a.frame_a);
            m.connect(drive_a.frame_b, beam.frame_a);
            m.connect(ground_b.frame_b, drive_b.frame_a);
            m.connect(drive_b.frame_b, beam.frame_b);
          }};
}

// ---- RigidFourBar

std::vector<ParamSpec> four_bar_params() {
  return {{"a", 0.4, "m", "crank: from the pivot at the origin to the coupler",
           ParamRange::between(1e-3, 1e3)},
          {"b", 1.2, "m", "coupler", ParamRange::between(1e-3, 1e3)},
          {"c", 0.8, "m", "rocker: from the coupler to the pivot at (d, 0, 0)",
           ParamRange::between(1e-3, 1e3)},
          {"d", 1.0, "m", "ground link: the distance of the two pivots",
           ParamRange::between(1e-3, 1e3)},
          {"mu", 1.0, "kg/m", "mass per length of the three moving links (slender rods)",
           ParamRange::between(1e-6, 1e6)},
          {"theta0", -60.0, "deg", "start angle of the crank from x (released from rest)",
           ParamRange::between(-360.0, 360.0)},
          {"damping", 0.0, "N.m.s/rad", "viscous damping in every joint",
           ParamRange::between(0.0, 1e6)}};
}

/// A slender rod of length l along x of its frame_a (reversed: along −x, frame_a at the far end).
BodyShape::Params rod(double l, double mu, bool reversed) {
  BodyShape::Params b;
  const double s = reversed ? -1.0 : 1.0;
  b.r_AB = Vec3d(s * l, 0, 0);
  b.mass.m = mu * l;
  b.mass.r_CM = Vec3d(s * l / 2, 0, 0);
  const double I = b.mass.m * l * l / 12.0;
  b.mass.I = Vec3d(0.0, I, I).asDiagonal();
  return b;
}

/// The link angles (θ1, θ2, θ3 from x) of the four-bar hanging below its pivots with the crank
/// at θ1: the coupler's far end is the lower intersection of two circles.
Vec3d four_bar_angles(const ParamValues& p) {
  const double a = p("a"), b = p("b"), c = p("c"), d = p("d");
  const double t1 = p("theta0") * kDegree;
  const Vec2<double> B(a * std::cos(t1), a * std::sin(t1)), D(d, 0.0);
  const Vec2<double> BD = D - B;
  const double e = BD.norm();
  if (!(e <= b + c && e >= std::abs(b - c)))
    p.reject("theta0", "the links cannot meet at this crank angle (|BD| = " + exact_text(e) +
                           " m against b + c and |b − c|)");
  const double along = (b * b - c * c + e * e) / (2 * e), across = std::sqrt(b * b - along * along);
  const Vec2<double> mid = B + along * BD / e, normal(-BD.y() / e, BD.x() / e);
  const Vec2<double> C1 = mid + across * normal, C2 = mid - across * normal;
  const Vec2<double> C = C1.y() < C2.y() ? C1 : C2;
  return Vec3d(t1, std::atan2(C.y() - B.y(), C.x() - B.x()),
               std::atan2(D.y() - C.y(), D.x() - C.x()));
}

Revolute::Params hinge(double phi, double damping) {
  Revolute::Params r;
  r.n = Vec3d(0, 0, 1);
  r.axis.start = phi;
  r.axis.d = damping;
  return r;
}

void build_four_bar(Model& m, const ParamValues& p, bool reversed) {
  const Vec3d th = four_bar_angles(p);
  const double mu = p("mu"), dmp = p("damping");
  auto& world = m.add<World>("world");
  auto& ground = m.add<FixedTranslation>("ground", FixedTranslation::Params{Vec3d(p("d"), 0, 0)});
  m.connect(world.frame_b, ground.frame_a);
  if (!reversed) {  // A → rev1 → link1 → rev2 → link2 → rev3 → link3 → rev4 → D
    auto& rev1 = m.add<Revolute>("rev1", hinge(th(0), dmp));
    auto& link1 = m.add<BodyShape>("link1", rod(p("a"), mu, false));
    auto& rev2 = m.add<Revolute>("rev2", hinge(th(1) - th(0), dmp));
    auto& link2 = m.add<BodyShape>("link2", rod(p("b"), mu, false));
    auto& rev3 = m.add<Revolute>("rev3", hinge(th(2) - th(1), dmp));
    auto& link3 = m.add<BodyShape>("link3", rod(p("c"), mu, false));
    auto& rev4 = m.add<Revolute>("rev4", hinge(-th(2), dmp));
    m.connect(world.frame_b, rev1.frame_a);
    m.connect(rev1.frame_b, link1.frame_a);
    m.connect(link1.frame_b, rev2.frame_a);
    m.connect(rev2.frame_b, link2.frame_a);
    m.connect(link2.frame_b, rev3.frame_a);
    m.connect(rev3.frame_b, link3.frame_a);
    m.connect(link3.frame_b, rev4.frame_a);
    m.connect(rev4.frame_b, ground.frame_b);
  } else {  // every joint and link turned round, added and connected from D back to A
    auto& rev4 = m.add<Revolute>("rev4", hinge(th(2), dmp));
    auto& link3 = m.add<BodyShape>("link3", rod(p("c"), mu, true));
    auto& rev3 = m.add<Revolute>("rev3", hinge(th(1) - th(2), dmp));
    auto& link2 = m.add<BodyShape>("link2", rod(p("b"), mu, true));
    auto& rev2 = m.add<Revolute>("rev2", hinge(th(0) - th(1), dmp));
    auto& link1 = m.add<BodyShape>("link1", rod(p("a"), mu, true));
    auto& rev1 = m.add<Revolute>("rev1", hinge(-th(0), dmp));
    m.connect(rev4.frame_a, ground.frame_b);
    m.connect(link3.frame_a, rev4.frame_b);
    m.connect(rev3.frame_a, link3.frame_b);
    m.connect(link2.frame_a, rev3.frame_b);
    m.connect(rev2.frame_a, link2.frame_b);
    m.connect(link1.frame_a, rev2.frame_b);
    m.connect(rev1.frame_a, link1.frame_b);
    m.connect(world.frame_b, rev1.frame_b);
  }
}

ModelSpec four_bar_spec(bool reversed) {
  return {reversed ? "RigidFourBarReversed" : "RigidFourBar",
          std::string("a crank-rocker four-bar of slender rods on revolute joints about z, "
                      "hanging in gravity, released from rest") +
              (reversed ? " (every joint and link turned round)" : ""),
          four_bar_params(), rigid_model_defaults(10.0, 1e-2),
          [reversed](Model& m, const ParamValues& p) { build_four_bar(m, p, reversed); }};
}

// ---- FlexibleSliderCrank

std::vector<ParamSpec> slider_crank_params() {
  std::vector<ParamSpec> p = {
      {"r", 0.15, "m", "crank length", ParamRange::between(1e-3, 10.0)},
      {"omega", 150.0, "rad/s", "crank speed, constant from t = 0", ParamRange::between(0, 1e4)},
      {"L", 0.3, "m", "connecting rod length (two DynBeam halves, rod1 and rod2)",
       ParamRange::between(1e-3, 10.0)},
      {"d", 6e-3, "m", "rod diameter (solid circle)", ParamRange::between(1e-5, 1.0)},
      {"E", 200e9, "Pa", "Young's modulus", ParamRange::between(1.0, 1e13)},
      {"G", 7.69e10, "Pa", "shear modulus (E/(2·(1 + ν)), ν = 0.3)",
       ParamRange::between(1.0, 1e13)},
      {"rho", 7870.0, "kg/m3", "density", ParamRange::between(1e-3, 1e5)},
      {"nelm", 4.0, "1", "beam elements in each half of the rod", ParamRange::count(1, 500)},
      {"material_damping", 1.0, "1",
       "1: strain-rate damping C = a2*K, zeta at f1 (a material property); 0: Rayleigh "
       "C = a1*m_ff + a2*K relative to each half's frame_a, zeta at f1 and f2",
       ParamRange::count(0, 1)},
      {"zeta", 0.01, "1", "damping ratio at f1 (and f2 when material_damping = 0); 0: none",
       ParamRange::between(0.0, 10.0)},
      {"f1", 131.8, "Hz",
       "frequency where the damping ratio is zeta (first bending mode of the pinned rod)",
       ParamRange::positive(1e9)},
      {"f2", 1000.0, "Hz", "second frequency of the Rayleigh fit, > f1 (material_damping = 0)",
       ParamRange::positive(1e9)},
      {"m_crank", 0.1, "kg", "crank mass (it is driven, so its inertia loads only the drive)",
       ParamRange::between(1e-9, 1e6)},
      {"m_slider", 0.033, "kg", "slider mass", ParamRange::between(1e-9, 1e6)}};
  return p;
}

ModelSpec slider_crank_spec() {
  const SolverOptions o = defaults(0.2, 1e-4, 1e-6, 1e-9);
  return {"FlexibleSliderCrank",
          "a rigid crank r driven at omega about z, a flexible connecting rod (a steel DynBeam "
          "in two halves, pinned at both ends) and a slider on a prismatic joint along x, no "
          "gravity; the rod's mid-span deflection is rod1.frame_b against the chord",
          slider_crank_params(), o, [](Model& m, const ParamValues& p) {
            auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
            Revolute::Params drive;
            drive.n = Vec3d(0, 0, 1);
            const double span = 1e9;  // a constant rate: a ramp that ends long after any run
            drive.axis.motion = TimeFunction::ramp(p("omega") * span, span);
            auto& crank_joint = m.add<Revolute>("crank_joint", drive);
            BodyShape::Params crank = rod(p("r"), p("m_crank") / p("r"), false);
            auto& crank_body = m.add<BodyShape>("crank", crank);
            auto& rod_joint = m.add<Revolute>("rod_joint", hinge(0.0, 0.0));
            DynBeam::Params half;
            half.beam.L = p("L") / 2;
            half.beam.nelm = p.count("nelm");
            half.beam.E = p("E");
            half.beam.G = p("G");
            half.beam.rho = p("rho");
            half.beam.section = CrossSection::circle(p("d"));
            half.damping = beam_damping(p);
            auto& rod1 = m.add<DynBeam>("rod1", half);
            auto& rod2 = m.add<DynBeam>("rod2", half);
            auto& pin = m.add<Revolute>("pin", hinge(0.0, 0.0));
            RigidBody::Params sb;
            sb.mass.m = p("m_slider");
            sb.mass.I = Mat3d::Zero();
            auto& slider = m.add<RigidBody>("slider", sb);
            Prismatic::Params sp;
            sp.n = Vec3d(1, 0, 0);
            sp.axis.start = p("r") + p("L");
            auto& slide = m.add<Prismatic>("slide", sp);
            m.connect(world.frame_b, crank_joint.frame_a);
            m.connect(crank_joint.frame_b, crank_body.frame_a);
            m.connect(crank_body.frame_b, rod_joint.frame_a);
            m.connect(rod_joint.frame_b, rod1.frame_a);
            m.connect(rod1.frame_b, rod2.frame_a);
            m.connect(rod2.frame_b, pin.frame_a);
            m.connect(pin.frame_b, slider.frame_a);
            m.connect(world.frame_b, slide.frame_a);
            m.connect(slide.frame_b, slider.frame_a);
          }};
}

}  // namespace

std::vector<ModelSpec> loop_specs() {
  return {clamped_spec(false),  clamped_spec(true),  both_ends_spec(),
          four_bar_spec(false), four_bar_spec(true), slider_crank_spec()};
}

}  // namespace flexframe
