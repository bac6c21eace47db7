// The thesis models: every connection direction, chains, and what each must agree with.
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

Vec3d position(const test::Assembled& a, const std::vector<double>& y, const std::string& frame) {
  return Vec3d(y[a.dae.find(frame + ".r_0[1]")], y[a.dae.find(frame + ".r_0[2]")],
               y[a.dae.find(frame + ".r_0[3]")]);
}

class ReversedVariant : public ::testing::TestWithParam<const char*> {};

TEST_P(ReversedVariant, EqualsTheForwardModel) {
  const std::string name = GetParam();
  auto a = test::assemble_named(name), b = test::assemble_named(name + "Reversed");
  SolverOptions o = find_model(name).defaults;
  o.t_end = 0.03;  // the first transient: a few periods of the first mode
  const auto ta = test::simulate_into_memory(a.dae, o), tb = test::simulate_into_memory(b.dae, o);
  ASSERT_EQ(ta.t.size(), tb.t.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < ta.t.size(); ++k)
    for (int i = 1; i <= 3; ++i) {
      const std::string u = "beam.u_b[" + std::to_string(i) + "]";
      worst = std::max(worst, std::abs(ta(u, k) - tb(u, k)));
      scale = std::max(scale, std::abs(ta(u, k)));
    }
  EXPECT_LE(worst, 1e-9 * scale);
}

INSTANTIATE_TEST_SUITE_P(ThesisTests, ReversedVariant,
                         ::testing::Values("ForceXZTorqueXZ", "ForceYGTorqueY", "TranslationX",
                                           "TranslationY", "TranslationZ", "ReactionForces",
                                           "ReactionTorques"));

TEST(ThesisStructure, ForwardReversedAndFlippedAreIndexOneWithTheSameCounts) {
  const auto f = test::assemble_named("ForceXZTorqueXZ");
  for (const char* other : {"ForceXZTorqueXZReversed", "ForceXZTorqueXZFlipped"}) {
    const auto o = test::assemble_named(other);
    EXPECT_EQ(o.dae.structure().index, 1) << other;
    EXPECT_EQ(o.dae.structure().n_unknowns, f.dae.structure().n_unknowns) << other;
    EXPECT_EQ(o.dae.structure().states.size(), f.dae.structure().states.size()) << other;
  }
  EXPECT_EQ(f.dae.structure().index, 1);
}

/// Relative difference of the static world displacement of the tip (at x = 1 m) of two models.
double static_tip_mismatch(const std::string& model_a, const test::Params& params_a,
                           const std::string& frame_a, const std::string& model_b,
                           const test::Params& params_b, const std::string& frame_b) {
  auto a = test::assemble_named(model_a, params_a), b = test::assemble_named(model_b, params_b);
  const Vec3d tip(1.0, 0.0, 0.0);
  const Vec3d u_a = position(a, solve_static(a.dae).y, frame_a) - tip;
  const Vec3d u_b = position(b, solve_static(b.dae).y, frame_b) - tip;
  return (u_a - u_b).norm() / u_a.norm();
}

/// Static world displacement of the loaded point for the forward and the flipped cantilever.
double flipped_mismatch(double scale) {
  return static_tip_mismatch("ForceXZTorqueXZ", {{"scale", scale}}, "beam.frame_b",
                             "ForceXZTorqueXZFlipped", {{"scale", scale}}, "beam.frame_a");
}

TEST(FlippedBeam, LoadedPointMovesLikeTheForwardOneUpToSecondOrderGeometry) {
  // the flipped beam's tangent frame sits at the loaded end, so world-fixed loads rotate with it
  // there: a second-order difference, whose relative size falls in proportion to the load
  const double d3 = flipped_mismatch(1e-3), d4 = flipped_mismatch(1e-4),
               d5 = flipped_mismatch(1e-5);
  EXPECT_LT(d3, 1e-3);
  EXPECT_NEAR(d3 / d4, 10.0, 0.5);
  EXPECT_NEAR(d4 / d5, 10.0, 0.5);
}

/// Largest difference of the free end's motion relative to the driven end, forward against
/// flipped, over the first 0.05 s, relative to its amplitude. Undamped: Rayleigh damping
/// C = α1·m_ff + α2·K acts on the deformation rates relative to frame_a, which is the driven end
/// in one model and the free end in the other, so with α1 > 0 the two are different systems.
double translation_flip_mismatch(double scale) {
  auto f = test::assemble_named("TranslationY", {{"scale", scale}, {"zeta", 0.0}});
  auto g = test::assemble_named("TranslationYFlipped", {{"scale", scale}, {"zeta", 0.0}});
  SolverOptions o = test::tight(0.05, 1e-3);
  o.atol = 1e-14;
  const auto tf = test::simulate_into_memory(f.dae, o), tg = test::simulate_into_memory(g.dae, o);
  double worst = 0, amplitude = 0;
  for (std::size_t k = 0; k < tf.t.size(); ++k) {
    const double a = tf("beam.frame_b.r_0[2]", k) - tf("beam.frame_a.r_0[2]", k);
    const double b = tg("beam.frame_a.r_0[2]", k) - tg("beam.frame_b.r_0[2]", k);
    worst = std::max(worst, std::abs(a - b));
    amplitude = std::max(amplitude, std::abs(a));
  }
  return worst / amplitude;
}

TEST(FlippedBeam, TranslationDrivenAtFrameBMovesLikeTheForwardOne) {
  // a transverse base motion has no first-order coupling into the axis, so the second-order
  // difference sits below the integration error (about 1e-8 at rtol 1e-10): a first-order
  // inconsistency (a rotary inertia counted for rigid but not for elastic rotation gave 2e-3)
  // shows far above it
  for (double scale : {1e-3, 1e-5}) EXPECT_LT(translation_flip_mismatch(scale), 1e-6) << scale;
}

double chain_mismatch(double scale) {
  return static_tip_mismatch("Beam15", {{"scale", scale}}, "beam.frame_b", "BeamChain",
                             {{"k", 3.0}, {"nelm", 5.0}, {"scale", scale}}, "beam3.frame_b");
}

TEST(BeamChain, ThreeByFiveEqualsFifteenElementsUpToSecondOrderGeometry) {
  // each link has its own floating frame: the chain differs from one beam at second order only
  const double d3 = chain_mismatch(1e-3), d4 = chain_mismatch(1e-4), d5 = chain_mismatch(1e-5);
  EXPECT_LT(d3, 1e-3);
  EXPECT_NEAR(d3 / d4, 10.0, 0.5);
  EXPECT_NEAR(d4 / d5, 10.0, 0.5);
}

/// Largest distance between the tip histories of two models over 1 s, relative to the largest
/// tip displacement: the whole damped history, not only the statics.
double tip_history_mismatch(const std::string& model_a, const test::Params& params_a,
                            const std::string& tip_a, const std::string& model_b,
                            const test::Params& params_b, const std::string& tip_b) {
  auto a = test::assemble_named(model_a, params_a), b = test::assemble_named(model_b, params_b);
  SolverOptions o = find_model(model_a).defaults;
  o.rtol = 1e-9;
  const auto ta = test::simulate_into_memory(a.dae, o), tb = test::simulate_into_memory(b.dae, o);
  EXPECT_EQ(ta.t.size(), tb.t.size());
  const Vec3d tip(1.0, 0.0, 0.0);
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < std::min(ta.t.size(), tb.t.size()); ++k) {
    const Vec3d ua = position(a, ta.y[k], tip_a) - tip, ub = position(b, tb.y[k], tip_b) - tip;
    worst = std::max(worst, (ua - ub).norm());
    peak = std::max(peak, ua.norm());
  }
  return worst / peak;
}

// The figures: with the thesis's Rayleigh damping (relative to frame_a) the chain's tip
// was 0.24 to 1.31 of the single beam's and the flipped beam's history 25 % off. With strain-rate
// damping the chain and the flipped beam are the same material, damped the same way: what is left
// is the second-order geometry of the separate floating frames (9.6e-5 of the peak for the flipped
// beam at this load, below the 1e-3 bound with a factor of 10).
TEST(MaterialDamping, ChainOfThreeEqualsOneBeamOverTheWholeDampedHistory) {
  const test::Params p{{"material_damping", 1.0}, {"scale", 1e-4}};
  test::Params chain = p;
  chain.push_back({"k", 3.0});
  EXPECT_LT(tip_history_mismatch("Beam15", p, "beam.frame_b", "BeamChain", chain, "beam3.frame_b"),
            1e-3);
}

TEST(MaterialDamping, FlippedBeamEqualsTheForwardOneOverTheWholeDampedHistory) {
  const test::Params p{{"material_damping", 1.0}, {"exact_port", 1.0}, {"scale", 1e-4}};
  EXPECT_LT(tip_history_mismatch("ForceXZTorqueXZ", p, "beam.frame_b", "ForceXZTorqueXZFlipped", p,
                                 "beam.frame_a"),
            1e-3);
}

TEST(MaterialDamping, TheThesisRayleighDampingDependsOnWhichEndIsFrameA) {
  // the counter-test: the same comparison with the thesis's damping fails by far (25 % measured),
  // so the two tests above can fail
  const test::Params p{{"material_damping", 0.0}, {"zeta", 0.05}, {"scale", 1e-4}};
  EXPECT_GT(tip_history_mismatch("ForceXZTorqueXZ", p, "beam.frame_b", "ForceXZTorqueXZFlipped", p,
                                 "beam.frame_a"),
            0.05);
}

TEST(BeamChain, AHundredBeamsAssembleAndRun) {
  auto a = test::assemble_named("BeamChain", {{"k", 100.0}, {"nelm", 1.0}});
  EXPECT_EQ(a.dae.structure().index, 1);
  SolverOptions o;
  o.t_end = 1e-3;
  o.dt_out = 1e-4;
  EXPECT_NO_THROW(test::simulate_into_memory(a.dae, o));
}

TEST(TwoBeamsAndBody, RunsWhereDymolaCrashedAndSettlesOnItsStaticEquilibrium) {
  auto a = test::assemble_named("TwoBeamsAndBody");
  const SolverOptions o = find_model("TwoBeamsAndBody").defaults;  // 1 s
  const auto tr = test::simulate_into_memory(a.dae, o);
  const std::vector<double> rest = solve_static(a.dae).y;
  const Vec3d tip_rest = position(a, rest, "beam2.frame_b");
  const Vec3d tip_start(1.1, 0.0, 0.0);  // 0.5 m beam, 0.1 m body, 0.5 m beam
  const double deflection = (tip_rest - tip_start).norm();
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const Vec3d tip = position(a, tr.y[k], "beam2.frame_b");
    // bounded: a damped step response overshoots its static deflection by less than 100 %
    EXPECT_LT((tip - tip_start).norm(), 2.0 * deflection) << tr.t[k];
  }
  // and after 1 s it is close to where the static solve says: the 2 kg body lowers the first
  // mode, whose Rayleigh damping the calibration did not aim at (measured 3e-3 of the deflection)
  EXPECT_LT((position(a, tr.y.back(), "beam2.frame_b") - tip_rest).norm(), 1e-2 * deflection);
}

}  // namespace
}  // namespace flexframe

namespace flexframe {
namespace {

TEST(MaterialDamping, EveryBeamModelTakesTheSwitchWithItsDocumentedDefault) {
  // 0 for the seven thesis tests and their Reversed variants (the calibrated Rayleigh damping of
  // the thesis), 1 for every other model with a beam
  const std::vector<std::string> thesis = {"ForceXZTorqueXZ", "ForceYGTorqueY", "TranslationX",
                                           "TranslationY",    "TranslationZ",   "ReactionForces",
                                           "ReactionTorques"};
  int beams = 0;
  for (const ModelSpec& m : models()) {
    auto has = [&](const char* name) {
      for (const ParamSpec& p : m.params)
        if (p.name == name) return true;
      return false;
    };
    // a massless beam (StiffBeamTipLoad: no rho) has no mode to put zeta at; alpha2 is its C/K
    if (!has("nelm") || !has("rho")) continue;
    ++beams;
    bool is_thesis = false;
    for (const std::string& t : thesis) is_thesis |= m.name == t || m.name == t + "Reversed";
    for (const ParamSpec& p : m.params) {
      if (p.name == "material_damping") {
        EXPECT_EQ(p.value, is_thesis ? 0.0 : 1.0) << m.name;
      }
    }
    EXPECT_TRUE(has("material_damping")) << m.name;
  }
  EXPECT_GE(beams, 14 + 7);  // the thesis tests with their Reversed variants, and the others
}

}  // namespace
}  // namespace flexframe
