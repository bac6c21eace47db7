// StiffBeam: the massless beam condensed onto frame_b — exact tip statics, a tip mass swinging
// at sqrt(3EI/(m·L³)), and the refusal of a model without inertia at frame_b.
#include "components/stiff_beam.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "components/fixed.hpp"
#include "components/forces.hpp"
#include "components/rigid_body.hpp"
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

TEST(StiffBeam, WithoutInertiaAtFrameBTheModelIsRefused) {
  try {
    TipMass s(/*with_body=*/false);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(),
                ::testing::AllOf(::testing::HasSubstr("structural index"),
                                 ::testing::HasSubstr("beam"), ::testing::HasSubstr("inertia")));
  }
}

}  // namespace
}  // namespace flexframe
