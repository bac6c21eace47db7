// StiffBeam: the massless beam condensed onto frame_b — exact tip statics, a tip mass swinging
// at sqrt(3EI/(m·L³)); with loads alone at frame_b, the massless form: the tip follows the load
// at every instant, its rates from the differentiated equations.
#include "flexframe/components/stiff_beam.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kP = 1000.0, kTipMass = 2.0;

/// Clamped StiffBeam with a point mass and a constant world force F_y at frame_b; no gravity.
struct TipMass {
  Model m;
  BeamSpec b;  // before dae: build() reads it
  Dae dae;
  explicit TipMass(bool with_body = true) : dae(build(with_body)) {}
  Dae build(bool with_body) {
    m.add<World>("world", World::Params{Vec3d::Zero()});
    auto& clamp = m.add<Fixed>("clamp");
    auto& beam = m.add<StiffBeam>("beam", StiffBeam::Params{b, 0.0});
    auto& force = m.add<WorldForce>(
        "force", WorldForce::Params{{TimeFunction(), TimeFunction::constant(kP), TimeFunction()}});
    m.connect(clamp.frame_b, beam.frame_a);
    m.connect(beam.frame_b, force.frame_b);
    if (with_body) {
      RigidBody::Params bp;
      bp.mass.m = kTipMass;
      bp.mass.I = Mat3d::Identity() * 1e-4;  // nearly a point mass: I/(m·L²) = 5e-5
      auto& tip = m.add<RigidBody>("tip", bp);
      m.connect(beam.frame_b, tip.frame_a);
    }
    return assemble(m);
  }
};

TEST(StiffBeam, CondensedStiffnessGivesTheExactTipStatics) {
  TipMass s;
  const double EI = s.b.E * s.b.section.I_z, L = s.b.L;
  const StaticResult r = solve_static(s.dae);
  // Hermite elements are nodally exact: the condensed tip stiffness is the continuum's
  EXPECT_NEAR(r.y[s.dae.find("beam.u_b[2]")] / (kP * L * L * L / (3 * EI)), 1.0, 1e-9);
  EXPECT_NEAR(r.y[s.dae.find("beam.theta_b[3]")] / (kP * L * L / (2 * EI)), 1.0, 1e-9);
}

TEST(StiffBeam, TipMassOscillatesAtTheCantileverFrequency) {
  TipMass s;
  const double EI = s.b.E * s.b.section.I_z, L = s.b.L;
  const double w = std::sqrt(3 * EI / (kTipMass * L * L * L)), u_s = kP * L * L * L / (3 * EI);
  SolverOptions o = test::tight(3 * 2 * 3.14159265358979323846 / w, 1e-3);
  const auto tr = test::simulate_into_memory(s.dae, o);
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    worst = std::max(worst, std::abs(tr("beam.u_b[2]", k) - u_s * (1 - std::cos(w * tr.t[k]))));
  // a step load on an undamped mass-spring: u = u_s·(1 − cos ωt). The tip's rotary inertia
  // (I/(m·L²) = 5e-5) couples in through the beam's v–θ stiffness and lowers ω by a few 1e-4,
  // about 1e-3 of u_s after three periods (measured 9.7e-4); a wrong stiffness term shows at 1e-2
  EXPECT_LT(worst / u_s, 3e-3);
}

TEST(StiffBeam, ALargeRotationWarnsAndSaysWhatToDoWithoutSegments) {
  // a StiffBeam has no `segments`: its warning must not tell the user to set one
  TipMass s;
  std::vector<double> y = solve_static(s.dae).y;
  y[s.dae.find("beam.q[6]")] = 0.25;  // theta_b[3]: 2.5 times the 0.1 rad limit
  Dae::Workspace ws = s.dae.make_workspace();
  std::vector<std::pair<const Component*, std::string>> found;
  s.dae.check_solution(y.data(), ws, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_THAT(found[0].second, ::testing::AllOf(::testing::HasSubstr("0.25 rad"),
                                                ::testing::HasSubstr("chain of at least 3"),
                                                ::testing::Not(::testing::HasSubstr("--set"))));
}

/// A StiffBeam whose frame_a turns about z by a prescribed phi(t), loaded at frame_b by loads
/// only: the massless form (no inertia anywhere past the revolute). Default: clamped.
struct LoadedOnly {
  Model m;
  BeamSpec b;
  double alpha2 = 0.0;
  LoadFunctions force{TimeFunction(), TimeFunction::sine(kP, 5.0), TimeFunction()};
  std::optional<TimeFunction> phi;
  bool reversed = false;  // frame_b held, the load at frame_a
  Dae build() {
    m.add<World>("world", World::Params{Vec3d::Zero()});
    auto& clamp = m.add<Fixed>("clamp");
    auto& beam = m.add<StiffBeam>("beam", StiffBeam::Params{b, alpha2});
    auto& load = m.add<WorldForce>("force", WorldForce::Params{force});
    const Frame& held = reversed ? beam.frame_b : beam.frame_a;
    const Frame& loaded = reversed ? beam.frame_a : beam.frame_b;
    if (phi) {
      Revolute::Params rp;
      rp.axis.motion = *phi;
      auto& drive = m.add<Revolute>("drive", rp);
      m.connect(clamp.frame_b, drive.frame_a);
      m.connect(drive.frame_b, held);
    } else {
      m.connect(clamp.frame_b, held);
    }
    m.connect(loaded, load.frame_b);
    return assemble(m);
  }
};

/// The largest deviations of a frame's y position, velocity and acceleration from the
/// quasi-static c·F(t), F = P·sin(ω·t), each relative to its amplitude c·P, c·P·ω, c·P·ω².
struct TipDeviation {
  double r = 0, v = 0, a = 0;
};
TipDeviation tip_deviation(const test::Trajectory& tr, const std::string& frame, double c, double P,
                           double w) {
  TipDeviation d;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double F = P * std::sin(w * tr.t[k]), Fd = P * w * std::cos(w * tr.t[k]);
    d.r = std::max(d.r, std::abs(tr(frame + ".r_0[2]", k) - c * F) / (c * P));
    d.v = std::max(d.v, std::abs(tr(frame + ".v_0[2]", k) - c * Fd) / (c * P * w));
    d.a = std::max(d.a, std::abs(tr(frame + ".a_0[2]", k) + c * w * w * F) / (c * P * w * w));
  }
  return d;
}

TEST(StiffBeam, ALoadAloneMovesItsTipQuasiStaticallyWithExactRates) {
  // No inertia: u_y = F(t)·L³/(3EI) at every instant, so frame_b's velocity and acceleration
  // are Ḟ·L³/(3EI) and F̈·L³/(3EI), which only the differentiated load and elastic equations
  // (the flow rates) can give. Q_u = T_relᵀ·T_b·F = T_a·F is exact, so is the closed form.
  LoadedOnly s;
  const Dae dae = s.build();
  EXPECT_EQ(dae.structure().index, 1);
  const double EI = s.b.E * s.b.section.I_z, L = s.b.L, c = L * L * L / (3 * EI);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.3, 1e-3));
  const double w = 2 * 3.14159265358979323846 * 5.0;
  const TipDeviation d = tip_deviation(tr, "beam.frame_b", c, kP, w);
  // algebraic unknowns, solved by Newton to a fraction of atol = 1e-12 at every step: nothing
  // is integrated, so the error is the Newton tolerance's (a wrong rate term is O(1) off)
  EXPECT_LT(d.r, 1e-8);
  EXPECT_LT(d.v, 1e-8);
  EXPECT_LT(d.a, 1e-8);
  // energy: the load's power F·v_b all goes into E_el = ½·c·F² (no mass, no damping, a clamp)
  double worst_e = 0, worst_p = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double F = kP * std::sin(w * tr.t[k]), Fd = kP * w * std::cos(w * tr.t[k]);
    worst_e = std::max(worst_e, std::abs(tr("beam.E_el", k) - 0.5 * c * F * F));
    worst_p = std::max(worst_p, std::abs(tr("force.power", k) - c * F * Fd));
  }
  EXPECT_LT(worst_e / (0.5 * c * kP * kP), 1e-8);
  EXPECT_LT(worst_p / (c * kP * kP * w), 1e-8);
  EXPECT_NEAR(tr("der(force.frame_b.f[2])", 0), -kP * w, 1e-6 * kP * w);  // −Ḟ at t = 0
}

TEST(StiffBeam, OnATurningSupportItsTipFollowsTheClosedForm) {
  // frame_a turns by phi(t) about z; the world force F = (0, P, 0) is, in frame_a,
  // F_a = T_a·F = P·(sin φ, cos φ, 0), and Q_u = T_a·F exactly, so u = (F_a,x·L/EA,
  // F_a,y·L³/(3EI), 0) and r_b = T_aᵀ·(L + u_x, u_y, 0). Its velocity and acceleration by
  // central differences of that closed form (an independent computation) check the rate terms,
  // Coriolis and centripetal ones included.
  LoadedOnly s;
  s.force = {TimeFunction(), TimeFunction::constant(kP), TimeFunction()};
  s.phi = TimeFunction::sine(0.8, 2.0);
  const Dae dae = s.build();
  const double EI = s.b.E * s.b.section.I_z, EA = s.b.E * s.b.section.A, L = s.b.L;
  auto tip = [&](double t) {
    const double phi = s.phi->value(t);
    const double ux = kP * std::sin(phi) * L / EA, uy = kP * std::cos(phi) * L * L * L / (3 * EI);
    const double x = L + ux;
    return Vec3d(std::cos(phi) * x - std::sin(phi) * uy, std::sin(phi) * x + std::cos(phi) * uy,
                 0.0);
  };
  const auto tr = test::simulate_into_memory(dae, test::tight(0.5, 1e-2));
  const double h = 1e-4;
  double worst_r = 0, worst_v = 0, worst_a = 0, scale_v = 0, scale_a = 0;
  for (std::size_t k = 1; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const Vec3d r = tip(t), v = (tip(t + h) - tip(t - h)) / (2 * h),
                a = (tip(t + h) - 2 * r + tip(t - h)) / (h * h);
    for (int i = 0; i < 3; ++i) {
      const std::string n = "[" + std::to_string(i + 1) + "]";
      worst_r = std::max(worst_r, std::abs(tr("beam.frame_b.r_0" + n, k) - r(i)));
      worst_v = std::max(worst_v, std::abs(tr("beam.frame_b.v_0" + n, k) - v(i)));
      worst_a = std::max(worst_a, std::abs(tr("beam.frame_b.a_0" + n, k) - a(i)));
    }
    scale_v = std::max(scale_v, v.norm());
    scale_a = std::max(scale_a, a.norm());
  }
  // positions: Newton's tolerance on atol 1e-12 m; rates: the central differences' own error,
  // h²/6·|x⁽³⁾| ≈ 1e-8·|ẋ| for h = 1e-4 at these rates (4 rad/s·2π·2 Hz), and 1e-7 for the
  // second difference's h²/12·|x⁽⁴⁾| and its rounding ε·|x|/h² ≈ 2e-8 m/s²
  EXPECT_LT(worst_r, 1e-10);
  EXPECT_LT(worst_v / scale_v, 1e-6);
  EXPECT_LT(worst_a / scale_a, 1e-5);
}

TEST(StiffBeam, DampedItCreepsToItsLoad) {
  // C = α2·K: α2·K·q̇ + K·q = Q_b, so a constant load from rest gives
  // u(t) = u_s·(1 − e^(−t/α2)) and a tip velocity u_s·e^(−t/α2)/α2
  LoadedOnly s;
  s.alpha2 = 0.02;
  s.force = {TimeFunction(), TimeFunction::constant(kP), TimeFunction()};
  const Dae dae = s.build();
  const double EI = s.b.E * s.b.section.I_z, L = s.b.L, u_s = kP * L * L * L / (3 * EI);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.1, 1e-3));
  double worst_u = 0, worst_v = 0, worst_a = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double e = std::exp(-tr.t[k] / s.alpha2);
    worst_u = std::max(worst_u, std::abs(tr("beam.u_b[2]", k) - u_s * (1 - e)));
    worst_v = std::max(worst_v, std::abs(tr("beam.frame_b.v_0[2]", k) - u_s * e / s.alpha2));
    worst_a =
        std::max(worst_a, std::abs(tr("beam.frame_b.a_0[2]", k) + u_s * e / (s.alpha2 * s.alpha2)));
  }
  // integrated at rtol 1e-10: a few 1e-9 of the scale; a missing rate term is O(1)
  EXPECT_LT(worst_u / u_s, 1e-7);
  EXPECT_LT(worst_v / (u_s / s.alpha2), 1e-6);
  EXPECT_LT(worst_a / (u_s / (s.alpha2 * s.alpha2)), 1e-6);
}

TEST(StiffBeam, ReversedItCarriesTheSameLoad) {
  // frame_b held, the load at frame_a: the loaded end's deflection is F·L³/(3EI) again to first
  // order; the reversed beam's deformation is measured in the loaded end's tilted tangent frame,
  // where the load has an axial part F·sin θ, so the two differ at second order in the tip
  // rotation θ = F·L²/(2EI), the bound. A load of 10 N keeps θ = 1.4e-4, θ² = 1.9e-8 (at 1 kN
  // the difference measured 2.4e-7 of the deflection, θ² = 1.9e-4 there). A wrong rate term is
  // O(1) off in the velocity or the acceleration
  constexpr double kSmall = 10.0;
  LoadedOnly s;
  s.reversed = true;
  s.force = {TimeFunction(), TimeFunction::sine(kSmall, 5.0), TimeFunction()};
  const Dae dae = s.build();
  const double EI = s.b.E * s.b.section.I_z, L = s.b.L, c = L * L * L / (3 * EI);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.2, 1e-3));
  const double w = 2 * 3.14159265358979323846 * 5.0;
  const TipDeviation d = tip_deviation(tr, "beam.frame_a", c, kSmall, w);
  const double theta = kSmall * L * L / (2 * EI);
  EXPECT_LT(d.r, theta * theta);
  EXPECT_LT(d.v, theta * theta);
  EXPECT_LT(d.a, theta * theta);
}

TEST(StiffBeam, ChainedTheyEqualOneBeam) {
  // two StiffBeams of L/2 in a chain with a tip load: the massless form reaches through the
  // joint between them (both take it, their rates summed there) and the tip follows
  // F·L³/(3EI) as one beam's does, to second order in the rotation θ = F·L²/(2EI) at the joint
  // (10 N: θ² = 1.9e-8), velocity and acceleration alike: the bound 3·θ², a second-order
  // term's coefficient of order one (measured 0.35, 0.41 and 1.05 θ² for r, v, a)
  constexpr double kSmall = 10.0;
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  BeamSpec half;
  half.L = 0.5;
  half.nelm = 3;
  auto& b1 = m.add<StiffBeam>("b1", StiffBeam::Params{half, 0.0});
  auto& b2 = m.add<StiffBeam>("b2", StiffBeam::Params{half, 0.0});
  auto& load = m.add<WorldForce>(
      "force",
      WorldForce::Params{{TimeFunction(), TimeFunction::sine(kSmall, 5.0), TimeFunction()}});
  m.connect(clamp.frame_b, b1.frame_a);
  m.connect(b1.frame_b, b2.frame_a);
  m.connect(b2.frame_b, load.frame_b);
  const Dae dae = assemble(m);
  const BeamSpec whole;
  const double EI = whole.E * whole.section.I_z, L = whole.L, c = L * L * L / (3 * EI);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.2, 1e-3));
  const double w = 2 * 3.14159265358979323846 * 5.0;
  const TipDeviation d = tip_deviation(tr, "b2.frame_b", c, kSmall, w);
  const double theta = kSmall * L * L / (2 * EI);
  EXPECT_LT(d.r, 3 * theta * theta);
  EXPECT_LT(d.v, 3 * theta * theta);
  EXPECT_LT(d.a, 3 * theta * theta);
}

TEST(StiffBeam, EveryRateIsTheDerivativeOfItsQuantity) {
  // a 3-D load: a world force with three sines and a torque in frame_b with three, so every
  // tip rotation θ1..θ3, the Cardan map H and its rates, and the frame-resolved loads' rates
  // take part. Each stated rate against the central difference of its quantity over the dense
  // output (an independent computation); h = 1e-4 s at frequencies up to 20 Hz gives a
  // truncation of (2π·20·h)²/6 = 2.6e-5 of the scale, the bound 1e-4
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  auto& beam = m.add<StiffBeam>("beam", StiffBeam::Params{BeamSpec{}, 0.0});
  auto& push = m.add<WorldForce>(
      "push", WorldForce::Params{{TimeFunction::sine(3e4, 7.0), TimeFunction::sine(800.0, 5.0),
                                  TimeFunction::sine(600.0, 11.0, 0.3)}});
  auto& twist = m.add<FrameTorque>(
      "twist",
      FrameTorque::Params{{TimeFunction::sine(900.0, 13.0), TimeFunction::sine(300.0, 17.0, 1.0),
                           TimeFunction::sine(400.0, 20.0, 2.0)}});
  m.connect(clamp.frame_b, beam.frame_a);
  m.connect(beam.frame_b, push.frame_b);
  m.connect(beam.frame_b, twist.frame_b);
  const Dae dae = assemble(m);
  const double h = 1e-4;
  const auto tr = test::simulate_into_memory(dae, test::tight(0.06, h));
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"beam.frame_b.r_0[1]", "beam.frame_b.v_0[1]"},
      {"beam.frame_b.r_0[3]", "beam.frame_b.v_0[3]"},
      {"beam.frame_b.v_0[2]", "beam.frame_b.a_0[2]"},
      {"beam.frame_b.v_0[3]", "beam.frame_b.a_0[3]"},
      {"beam.frame_b.w[1]", "beam.frame_b.z[1]"},
      {"beam.frame_b.w[2]", "beam.frame_b.z[2]"},
      {"beam.q[4]", "beam.qd[4]"},
      {"beam.qd[5]", "beam.qdd[5]"},
      {"beam.q[6]", "beam.qd[6]"},
      {"beam.qd[2]", "beam.qdd[2]"},
      {"push.frame_b.f[1]", "der(push.frame_b.f[1])"},
      {"der(twist.frame_b.t[2])", "der(der(twist.frame_b.t[2]))"},
      {"beam.frame_a.t[3]", "der(beam.frame_a.t[3])"},
      {"der(beam.frame_a.f[2])", "der(der(beam.frame_a.f[2]))"}};
  for (const auto& [x, xd] : pairs) {
    double worst = 0, scale = 0;
    for (std::size_t k = 1; k + 1 < tr.t.size(); ++k) {
      const double fd = (tr(x, k + 1) - tr(x, k - 1)) / (tr.t[k + 1] - tr.t[k - 1]);
      worst = std::max(worst, std::abs(tr(xd, k) - fd));
      scale = std::max(scale, std::abs(tr(xd, k)));
    }
    EXPECT_GT(scale, 0.0) << xd;
    EXPECT_LT(worst, 1e-4 * scale) << xd << " against the difference of " << x;
  }
}

TEST(StiffBeam, OnAPendulumItsArmFollowsTheLoadWhileTheBodySwings) {
  // a free hinge carries a body and a massless arm loaded at its tip by a world force: the arm
  // takes the massless form, the body gives the hinge its acceleration. In the arm's frame_a,
  // turned by phi, the load is T_a·F, so u_y = c·P·cos(phi) at every instant (Q_u = T_a·F
  // exactly). The body's cut flows are at derivative level through its y' and stay out of
  // IDA's Newton test (a massless body's flows, left out locally, must not stop that)
  constexpr double kSmall = 10.0;
  Model m;
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& rev = m.add<Revolute>("rev");
  RigidBody::Params bp;
  bp.mass.m = 2.0;
  bp.mass.r_CM = Vec3d(-0.3, 0.0, 0.0);
  bp.mass.I = Mat3d::Identity() * 0.01;
  auto& body = m.add<RigidBody>("body", bp);
  auto& arm = m.add<StiffBeam>("arm", StiffBeam::Params{BeamSpec{}, 0.0});
  auto& load = m.add<WorldForce>(
      "force",
      WorldForce::Params{{TimeFunction(), TimeFunction::constant(kSmall), TimeFunction()}});
  m.connect(world.frame_b, rev.frame_a);
  m.connect(rev.frame_b, body.frame_a);
  m.connect(rev.frame_b, arm.frame_a);
  m.connect(arm.frame_b, load.frame_b);
  const Dae dae = assemble(m);
  int flows = 0;
  for (int i = 0; i < dae.size(); ++i) {
    const std::string& n = dae.variable_names()[i];
    if (n.rfind("body.frame_a.", 0) == 0 || n.rfind("rev.", 0) == 0)
      if (n.find(".f[") != std::string::npos || n.find(".t[") != std::string::npos) {
        ++flows;
        EXPECT_TRUE(dae.derivative_level()[i]) << n;
      }
  }
  EXPECT_GT(flows, 0);
  const BeamSpec b;
  const double c = b.L * b.L * b.L / (3 * b.E * b.section.I_z);
  const auto tr = test::simulate_into_memory(dae, test::tight(1.0, 1e-2));
  double worst = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    worst =
        std::max(worst, std::abs(tr("arm.u_b[2]", k) - c * kSmall * std::cos(tr("rev.phi", k))));
  double swing = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) swing = std::max(swing, tr("rev.phi", k));
  EXPECT_GT(swing, 2.0);  // it does swing: about φ = π/2, where the load pulls, from 0 to ≈ π
  // algebraic in the arm, the Newton tolerance on atol 1e-12 m: a wrong form is O(1) off
  EXPECT_LT(worst / (c * kSmall), 1e-7);
}

TEST(StiffBeam, WithFrameBOpenItFollowsItsSupportUndeformed) {
  // nothing at frame_b: a load of zero, so q = 0 at every instant and frame_b moves rigidly with
  // the turning support, r_b = T_aᵀ·(L, 0, 0), v_b = φ̇·(−sin φ, cos φ, 0)·L
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  Revolute::Params rp;
  rp.axis.motion = TimeFunction::sine(0.5, 1.0);
  auto& drive = m.add<Revolute>("drive", rp);
  auto& beam = m.add<StiffBeam>("beam", StiffBeam::Params{BeamSpec{}, 0.0});
  m.connect(clamp.frame_b, drive.frame_a);
  m.connect(drive.frame_b, beam.frame_a);
  const Dae dae = assemble(m);
  const auto tr = test::simulate_into_memory(dae, test::tight(0.5, 1e-2));
  const TimeFunction phi = TimeFunction::sine(0.5, 1.0);
  double worst = 0, worst_v = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double p = phi.value(tr.t[k]), pd = phi.first(tr.t[k]);
    worst = std::max(worst, std::abs(tr("beam.frame_b.r_0[2]", k) - std::sin(p)));
    worst_v = std::max(worst_v, std::abs(tr("beam.frame_b.v_0[1]", k) + pd * std::sin(p)));
    worst = std::max(worst, std::abs(tr("beam.q[2]", k)));
  }
  // exact up to the Newton tolerance on atol 1e-12
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worst_v, 1e-10);
}

TEST(StiffBeam, BehindAnotherMasslessLinkTheModelIsRefused) {
  // the massless form needs loads alone at the loaded end; a free hinge between the beam and the
  // load, with no body, leaves the hinge's acceleration undetermined: still index 3, refused
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  auto& beam = m.add<StiffBeam>("beam", StiffBeam::Params{BeamSpec{}, 0.0});
  auto& hinge = m.add<Revolute>("hinge");
  auto& load = m.add<WorldForce>(
      "force", WorldForce::Params{{TimeFunction(), TimeFunction::constant(kP), TimeFunction()}});
  m.connect(clamp.frame_b, beam.frame_a);
  m.connect(beam.frame_b, hinge.frame_a);
  m.connect(hinge.frame_b, load.frame_b);
  try {
    assemble(m);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("beam"),
                                           ::testing::HasSubstr("needs inertia")));
  }
}

}  // namespace
}  // namespace flexframe
