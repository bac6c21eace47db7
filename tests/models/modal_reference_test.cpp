// The modal reference (models/modal_reference.hpp): its per-mode closed forms against independent
// formulas and integration, its static limit against the cantilever's closed form, its histories
// against tight IDA runs of the same models, and its refusals.
#include "models/modal_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/core/errors.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using LD = long double;

/// Step response x(t) of x'' + 2ζω·x' + ω²·x = 1 from rest, the textbook formulas in long
/// double: the two exponentials (s2·e^{s1 t} − s1·e^{s2 t})/(s2 − s1) when over-damped.
LD textbook_step(LD w, LD zeta, LD t) {
  const LD sigma = zeta * w;
  LD h;
  if (zeta < 1) {
    const LD wd = w * std::sqrt(1 - zeta * zeta);
    h = std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
  } else if (zeta == 1) {
    h = std::exp(-sigma * t) * (1 + sigma * t);
  } else {
    const LD beta = w * std::sqrt(zeta * zeta - 1), s1 = -sigma + beta, s2 = -sigma - beta;
    h = (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s2 - s1);
  }
  return (1 - h) / (w * w);
}

TEST(ModalResponse, StepMatchesTheTextbookFormulasInLongDoubleAcrossCriticalDamping) {
  const double w = 7.0;
  for (double zeta : {0.0, 0.3, 1.0 - 1e-6, 1.0, 1.0 + 1e-6, 1.5, 30.0, 200.0})
    for (double t : {1e-4, 0.01, 0.1, 0.5, 2.0, 10.0}) {
      const double x = modal_step_response(w, zeta, t)(0);
      // long double keeps 19 digits; its own cancellation costs a factor 4ζ² (≤ 1.6e5 at
      // ζ = 200) or 1/√(ζ² − 1) near critical (≈ 700): still below 1e-13 of the static 1/ω²,
      // and the double closed form must be that good, near critical and strongly over-damped
      const double ref = static_cast<double>(textbook_step(w, zeta, t));
      EXPECT_NEAR(x, ref, 1e-13 / (w * w)) << "zeta " << zeta << " t " << t;
    }
}

TEST(ModalResponse, NearCriticalIsContinuousOnBothSides) {
  // ζ = 1 ± 1e-12: the closed forms must not divide a cancelled difference by a tiny ω_d or β
  const double w = 300.0;
  for (double t : {1e-5, 1e-3, 0.01, 0.05}) {
    const Eigen::Vector2d c = modal_step_response(w, 1.0, t);
    for (double zeta : {1.0 - 1e-12, 1.0 + 1e-12}) {
      const Eigen::Vector2d r = modal_step_response(w, zeta, t);
      // dx/dζ is of order t/ω: a change of 1e-12 in ζ moves x by less than 1e-11 of 1/ω²
      EXPECT_NEAR(r(0), c(0), 1e-11 / (w * w));
      EXPECT_NEAR(r(1), c(1), 1e-11 / w);
    }
  }
}

/// Classical RK4 on x'' + 2ζω·x' + ω²·x = p(t) from rest: an independent solution.
template <class F>
Eigen::Vector2d rk4(double w, double zeta, F p, double t_end, double dt) {
  auto rhs = [&](double t, const Eigen::Vector2d& y) {
    return Eigen::Vector2d(y(1), p(t) - 2.0 * zeta * w * y(1) - w * w * y(0));
  };
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d k1 = rhs(t, y), k2 = rhs(t + dt / 2, y + dt / 2 * k1),
                          k3 = rhs(t + dt / 2, y + dt / 2 * k2), k4 = rhs(t + dt, y + dt * k3);
    y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return y;
}

TEST(ModalResponse, StepAndSineFromRestMatchRungeKutta) {
  const double w = 5.0, Omega = 3.0, F_s = 1.3, F_c = -0.4, t_end = 3.0, dt = 1e-4;
  for (double zeta : {0.0, 0.2, 1.0, 4.0}) {
    // RK4's global error ∝ (λ·dt)⁴ with |λ| ≤ 2ζω = 40: below 1e-11 of the response here
    const Eigen::Vector2d step = modal_step_response(w, zeta, t_end);
    const Eigen::Vector2d step_rk = rk4(
        w, zeta, [](double) { return 1.0; }, t_end, dt);
    EXPECT_NEAR(step(0), step_rk(0), 1e-10 / (w * w)) << zeta;
    EXPECT_NEAR(step(1), step_rk(1), 1e-10 / w) << zeta;
    const Eigen::Vector2d sine = modal_sine_response(w, zeta, Omega, F_s, F_c, t_end);
    const Eigen::Vector2d sine_rk = rk4(
        w, zeta, [&](double t) { return F_s * std::sin(Omega * t) + F_c * std::cos(Omega * t); },
        t_end, dt);
    // the undamped mode's amplitude is F/|ω² − Ω²| = 1.4/16
    EXPECT_NEAR(sine(0), sine_rk(0), 1e-10) << zeta;
    EXPECT_NEAR(sine(1), sine_rk(1), 1e-10 * w) << zeta;
  }
}

const DynBeam& dyn_beam(const test::Assembled& a) {
  return dynamic_cast<const DynBeam&>(*a.model->find("beam"));
}

/// The reference at one time t, by column name.
ReferenceTable reference_at(const test::Assembled& a, double t) {
  return modal_reference(*a.model, a.dae, {0.0, t});
}

TEST(ModalReference, SettlesOnTheCantileverClosedFormUnderTipForceAndTorque) {
  const double s = 0.37;  // `scale`: every load times s
  for (double material : {0.0, 1.0}) {
    auto a =
        test::assemble_named("ForceXZTorqueXZ", {{"scale", s}, {"material_damping", material}});
    const BeamSpec& b = dyn_beam(a).beam();
    const double L = b.L, E = b.E, EIy = E * b.section.I_y, EIz = E * b.section.I_z;
    // the scene: 1000 N along world x and z and 1000 N·m about x and z at the tip, frame_a = world
    const double Fx = 1000 * s, Fz = 1000 * s, Mx = 1000 * s, Mz = 1000 * s;
    // slowest decay: the first mode, ζ·ω ≈ 0.118·258 = 30/s, or an over-damped mode's slow
    // root ≈ −1/α2 (≥ 1100/s): at 5 s every transient is below e^{−150}
    const ReferenceTable r = reference_at(a, 5.0);
    const double u[3] = {Fx * L / (E * b.section.A), Mz * L * L / (2 * EIz),
                         Fz * L * L * L / (3 * EIy)};
    const double th[3] = {Mx * L / (b.G * b.section.K_v), -Fz * L * L / (2 * EIy), Mz * L / EIz};
    for (int k = 0; k < 3; ++k) {
      const std::string i = "[" + std::to_string(k + 1) + "]";
      // Hermite elements are nodally exact for tip loads; what remains is the rounding of the
      // eigenvectors, ~ε·(ω_max/ω_1)² ≈ 2e-16·1.8e5 = 4e-11 relative at nelm 5
      EXPECT_NEAR(r.column("beam.u_b" + i)[1], u[k], 1e-10 * std::abs(u[k])) << i;
      EXPECT_NEAR(r.column("beam.theta_b" + i)[1], th[k], 1e-10 * std::abs(th[k])) << i;
      EXPECT_NEAR(r.column("beam.frame_b.r_0" + i)[1], (k == 0 ? L : 0.0) + u[k],
                  1e-10 * std::abs(u[k]) + 1e-15 * L)
          << i;
    }
  }
}

TEST(ModalReference, SettlesOnTheCantileverClosedFormUnderGravityAndTipLoads) {
  // ForceYGTorqueY: 1000 N along y and 1000 N·m about y at the tip, gravity 9.81 m/s² along −y:
  // the weight is a uniform load q = −ρ·A·9.81 [N/m]: v = F·L³/(3EI) + q·L⁴/(8EI),
  // v' = F·L²/(2EI) + q·L³/(6EI) (Hermite elements with the consistent load: nodally exact)
  auto a = test::assemble_named("ForceYGTorqueY");
  const BeamSpec& b = dyn_beam(a).beam();
  const double L = b.L, EIy = b.E * b.section.I_y, EIz = b.E * b.section.I_z;
  const double q = -b.rho * b.section.A * 9.81, F = 1000, M = 1000;
  const ReferenceTable r = reference_at(a, 5.0);
  const double v = F * L * L * L / (3 * EIz) + q * L * L * L * L / (8 * EIz);
  const double thz = F * L * L / (2 * EIz) + q * L * L * L / (6 * EIz);
  const double w = -M * L * L / (2 * EIy), thy = M * L / EIy;
  EXPECT_NEAR(r.column("beam.u_b[2]")[1], v, 1e-10 * std::abs(v));
  EXPECT_NEAR(r.column("beam.theta_b[3]")[1], thz, 1e-10 * std::abs(thz));
  EXPECT_NEAR(r.column("beam.u_b[3]")[1], w, 1e-10 * std::abs(w));
  EXPECT_NEAR(r.column("beam.theta_b[2]")[1], thy, 1e-10 * std::abs(thy));
  // no axial load, no torsion: zero up to the rounding of the modal sum
  EXPECT_NEAR(r.column("beam.u_b[1]")[1], 0.0, 1e-12 * std::abs(v));
  EXPECT_NEAR(r.column("beam.theta_b[1]")[1], 0.0, 1e-12 * std::abs(thy));
}

/// Largest difference over the history of the columns `names`, reference against IDA, relative
/// to the largest |value| of those columns.
double history_mismatch(const std::string& model, const test::Params& sets,
                        const std::vector<std::string>& names, double t_end) {
  auto a = test::assemble_named(model, sets);
  const SolverOptions o = test::tight(t_end, 1e-4);
  const test::Trajectory tr = test::simulate_into_memory(a.dae, o);
  const ReferenceTable r = modal_reference(*a.model, a.dae, tr.t);
  double worst = 0.0, peak = 0.0;
  for (const std::string& n : names) {
    const std::vector<double> ref = r.column(n);
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      worst = std::max(worst, std::abs(ref[k] - tr(n, k)));
      peak = std::max(peak, std::abs(ref[k]));
    }
  }
  return worst / peak;
}

const std::vector<std::string> kTip = {"beam.u_b[1]",     "beam.u_b[2]",     "beam.u_b[3]",
                                       "beam.theta_b[1]", "beam.theta_b[2]", "beam.theta_b[3]"};

TEST(ModalReference, MatchesTightIdaOnTheStepLoadedCantilever) {
  // With frame_a at rest the elastic equations are m_ff·q̈ + C·q̇ + K·q = Q_b exactly, and the
  // thesis's port (exact_port = 0) makes Q_b = T_a·F and T_a·τ exactly (T_relᵀ·T_b = T_a), so
  // the model is linear at any load: what remains is IDA's global error at rtol 1e-10, which
  // builds up to some 1e-8 of the peak over the first periods
  for (double material : {0.0, 1.0})
    EXPECT_LT(history_mismatch("ForceXZTorqueXZ", {{"material_damping", material}}, kTip, 0.05),
              2e-8)
        << "material_damping " << material;
}

TEST(ModalReference, MatchesTightIdaOnTheTranslatingBase) {
  // A prismatic keeps frame_a's orientation: ω = ż = 0, so the elastic equations are
  // m_ff·q̈ + C·q̇ + K·q = −S̄ᵀ·T_a·a_0(t) exactly, linear at any amplitude; IDA's error as above
  std::vector<std::string> names = kTip;
  for (const char* r : {"beam.frame_b.r_0[1]", "beam.frame_b.r_0[2]", "beam.frame_b.r_0[3]"})
    names.push_back(r);
  for (double material : {0.0, 1.0})
    EXPECT_LT(history_mismatch("TranslationY", {{"material_damping", material}}, names, 0.05), 2e-8)
        << "material_damping " << material;
}

TEST(ModalReference, ExactTorquePortDiffersAtSecondOrderInTheLoad) {
  // With exact_port = 1 the torque enters as H(θ)ᵀ·T_rel·T_a·τ = T_a·τ + O(θ·τ): the nonlinear
  // model differs from the linear reference by a fraction of order θ ≈ 4e-2·scale (the tip
  // rotation at scale 1 is 0.044 rad), so the mismatch must fall tenfold with the load
  const auto at = [](double scale) {
    return history_mismatch("ForceXZTorqueXZ", {{"exact_port", 1.0}, {"scale", scale}}, kTip, 0.02);
  };
  const double m2 = at(1e-2), m3 = at(1e-3);
  EXPECT_LT(m2, 0.2 * 1e-2);
  EXPECT_NEAR(m2 / m3, 10.0, 1.0);
}

void expect_refused(const std::string& model, const test::Params& sets, const std::string& says) {
  auto a = test::assemble_named(model, sets);
  try {
    modal_reference(*a.model, a.dae, {0.0, 0.01});
    ADD_FAILURE() << model << " was not refused";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(ModalReference, RefusesScenesItCannotSolve) {
  expect_refused("ForceXZTorqueXZFlipped", {}, "beam.frame_b is connected to clamp.frame_b");
  expect_refused("BeamChain", {}, "3 flexible bodies (beam1, beam2, beam3)");
  expect_refused("Pendulum", {}, "no flexible body");
  expect_refused("ForceXZTorqueXZ", {{"segments", 2.0}}, "segments = 2");
  expect_refused("FreeBeam", {}, "frame_a is free");
  expect_refused("TwoBeamsAndBody", {}, "2 flexible bodies");
  expect_refused("SpinUpBeam", {}, "(Revolute) is not part of a clamped-beam scene");
}

TEST(ModalReference, RefusesALoadThatIsNotAStep) {
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  DynBeam::Params bp;
  auto& beam = m.add<DynBeam>("beam", bp);
  auto& force = m.add<WorldForce>(
      "push", WorldForce::Params{{TimeFunction::ramp(10.0, 0.1), TimeFunction(), TimeFunction()}});
  m.connect(clamp.frame_b, beam.frame_a);
  m.connect(beam.frame_b, force.frame_b);
  const Dae dae = assemble(m);
  try {
    modal_reference(m, dae, {0.0, 0.01});
    ADD_FAILURE() << "a ramp was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("push (WorldForce) changes at t = 0.1 s"),
              std::string::npos)
        << e.what();
  }
}

/// World — slider — beam with the slider's axis as given; the refusal message, or "".
std::string slider_refusal(const AxisParams& axis) {
  Model m;
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  Prismatic::Params sp;
  sp.n = Vec3d(0, 1, 0);
  sp.axis = axis;
  auto& slider = m.add<Prismatic>("slider", sp);
  auto& beam = m.add<DynBeam>("beam", DynBeam::Params{});
  m.connect(world.frame_b, slider.frame_a);
  m.connect(slider.frame_b, beam.frame_a);
  const Dae dae = assemble(m);
  try {
    modal_reference(m, dae, {0.0, 0.01, 0.02});
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(ModalReference, RefusesABaseMotionThatIsNotAPrescribedSine) {
  AxisParams ramp;
  ramp.motion = TimeFunction::ramp(0.1, 0.5);  // ṡ constant, s̈ = 0: no Ω fits
  EXPECT_NE(slider_refusal(ramp).find("slider: the prescribed motion is not a sine"),
            std::string::npos)
      << slider_refusal(ramp);
  AxisParams late;
  late.motion = TimeFunction::sine(0.1, 10.0, 0.0, 0.0, 0.015);  // starts at 0.015 s, not at 0
  EXPECT_NE(slider_refusal(late).find("slider"), std::string::npos) << slider_refusal(late);
  AxisParams free;  // a free axis moves with the beam's reaction
  EXPECT_NE(slider_refusal(free).find("the axis is free"), std::string::npos)
      << slider_refusal(free);
}

TEST(ModalReference, MatchesTightIdaOnASineBaseMotionWithPhaseAndOffset) {
  // s = 0.02 + 0.1·sin(2π·10·t + 0.3): s̈(0) ≠ 0, so the fit needs both its sine and cosine
  // parts, and frame_a starts at s(0) ≠ 0; the equations are linear (ω = ż = 0), so IDA's
  // error at rtol 1e-10 bounds the difference, as for TranslationY
  Model m;
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  Prismatic::Params sp;
  sp.n = Vec3d(0, 0.6, 0.8);
  sp.axis.motion = TimeFunction::sine(0.1, 10.0, 0.3, 0.02);
  auto& slider = m.add<Prismatic>("slider", sp);
  DynBeam::Params bp;
  bp.damping = RayleighDamping::material(0.1, 41.13);
  auto& beam = m.add<DynBeam>("beam", bp);
  m.connect(world.frame_b, slider.frame_a);
  m.connect(slider.frame_b, beam.frame_a);
  const Dae dae = assemble(m);
  const test::Trajectory tr = test::simulate_into_memory(dae, test::tight(0.03, 1e-4));
  const ReferenceTable r = modal_reference(m, dae, tr.t);
  double worst = 0.0, peak = 0.0, worst_r = 0.0;
  for (const std::string& n : kTip) {
    const std::vector<double> ref = r.column(n);
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      worst = std::max(worst, std::abs(ref[k] - tr(n, k)));
      peak = std::max(peak, std::abs(ref[k]));
    }
  }
  for (int i = 1; i <= 3; ++i) {
    const std::string n = "beam.frame_b.r_0[" + std::to_string(i) + "]";
    const std::vector<double> ref = r.column(n);
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      worst_r = std::max(worst_r, std::abs(ref[k] - tr(n, k)));
  }
  EXPECT_LT(worst, 2e-8 * peak);
  EXPECT_LT(worst_r, 2e-8 * 0.12);  // the tip moves with the base, |s| ≤ 0.12 m
}

TEST(ModalReference, RefusesDampingThatCouplesTheModes) {
  // C = diag(1): not α1·m_ff + α2·K, so φᵀ·C·φ is full
  const BeamSpec spec;
  auto data = std::make_shared<FlexibleData>(*beam_data("beam", spec, RayleighDamping{}));
  data->C = sparse_from_dense(Eigen::MatrixXd::Identity(data->inv.n, data->inv.n));
  data->prepare("beam");
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  FlexibleBody::Params fp;
  fp.data = data;
  auto& beam = m.add<FlexibleBody>("beam", fp);
  m.connect(clamp.frame_b, beam.frame_a);
  const Dae dae = assemble(m);
  try {
    modal_reference(m, dae, {0.0, 0.01});
    ADD_FAILURE() << "coupling damping was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("the damping couples the modes"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flexframe
