// Scene files against the C++ builders: the thesis's seven tests ship as models/scenes/*.json,
// and each must declare the same parameters as its named model and give the identical DAE and
// the identical history, bit for bit, at the defaults and under --set. Also the expression
// language of scene values.
#include "models/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/core/errors.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

const char* const kThesisTests[] = {"ForceXZTorqueXZ", "ForceYGTorqueY", "TranslationX",
                                    "TranslationY",    "TranslationZ",   "ReactionForces",
                                    "ReactionTorques"};

std::string scene_path(const std::string& name) {
  return std::string(FLEXFRAME_SOURCE_DIR) + "/models/scenes/" + name + ".json";
}

class ThesisScene : public ::testing::TestWithParam<const char*> {};

TEST_P(ThesisScene, DeclaresTheNamedModelsParameters) {
  const ModelSpec& named = find_model(GetParam());
  const ModelSpec scene = load_scene(scene_path(GetParam()));
  EXPECT_EQ(scene.name, named.name);
  EXPECT_EQ(scene.description, named.description);
  ASSERT_EQ(scene.params.size(), named.params.size());
  for (std::size_t k = 0; k < named.params.size(); ++k) {
    const ParamSpec &a = named.params[k], &b = scene.params[k];
    SCOPED_TRACE(a.name);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.value, a.value);
    EXPECT_EQ(b.unit, a.unit);
    EXPECT_EQ(b.doc, a.doc);
    EXPECT_EQ(b.range_text(), a.range_text());  // the interval, whole or not, and the words
  }
  EXPECT_EQ(scene.defaults.t_end, named.defaults.t_end);
  EXPECT_EQ(scene.defaults.dt_out, named.defaults.dt_out);
  EXPECT_EQ(scene.defaults.rtol, named.defaults.rtol);
  EXPECT_EQ(scene.defaults.atol, named.defaults.atol);
}

TEST_P(ThesisScene, GivesTheIdenticalHistoryAsTheCppBuilder) {
  const ModelSpec scene = load_scene(scene_path(GetParam()));
  // the defaults, then settings that reach every kind of value: an element count, the load
  // scale (a factor in the scene's expressions), the damping switch and ratio, the section
  for (const test::Params& sets : {test::Params{}, test::Params{{"nelm", 3},
                                                                {"scale", -0.5},
                                                                {"material_damping", 1},
                                                                {"zeta", 0.05},
                                                                {"h", 0.04},
                                                                {"exact_port", 1}}}) {
    SCOPED_TRACE(sets.empty() ? "defaults" : "with --set");
    const auto named = test::assemble_named(GetParam(), sets);
    const auto model = build_model(scene, resolve_params(scene, sets));
    const Dae dae = assemble(*model, scene.name);
    ASSERT_EQ(dae.variable_names(), named.dae.variable_names());
    ASSERT_EQ(dae.output_names(), named.dae.output_names());
    ASSERT_EQ(dae.nnz(), named.dae.nnz());
    SolverOptions o = find_model(GetParam()).defaults;
    o.t_end = 0.01;  // a hundred outputs of the step or sine response: every state moves
    const auto a = test::simulate_into_memory(named.dae, o);
    const auto b = test::simulate_into_memory(dae, o);
    ASSERT_EQ(a.t, b.t);
    // the same components with the same doubles assemble to the same DAE: identical bits
    for (std::size_t k = 0; k < a.t.size(); ++k) ASSERT_EQ(a.y[k], b.y[k]) << "output " << k;
    EXPECT_EQ(a.stats.steps, b.stats.steps);
  }
}

INSTANTIATE_TEST_SUITE_P(SevenTests, ThesisScene, ::testing::ValuesIn(kThesisTests));

double eval(const std::string& text) {
  return evaluate_expression(text, [](const std::string& n, double& v) {
    if (n == "L") return v = 2.0, true;
    if (n == "scale") return v = -0.5, true;
    return false;
  });
}

TEST(SceneExpression, FollowsTheUsualPrecedenceAndFunctions) {
  EXPECT_EQ(eval("1000*scale"), -500.0);
  EXPECT_EQ(eval("L/2"), 1.0);
  EXPECT_EQ(eval("-L^2"), -4.0);    // ^ binds tighter than unary minus
  EXPECT_EQ(eval("2^3^2"), 512.0);  // and is right-associative
  EXPECT_EQ(eval("(1 + 2) * 3 - 4 / 8"), 8.5);
  EXPECT_DOUBLE_EQ(eval("sqrt(L) * cos(pi)"), -std::sqrt(2.0));
  EXPECT_EQ(eval("1e-3*L"), 2e-3);
  for (const char* bad : {"L +", "2 * (L", "Lx / 2", "foo(1)", "1 2", ""}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(eval(bad), std::invalid_argument);
  }
}

}  // namespace
}  // namespace flexframe
