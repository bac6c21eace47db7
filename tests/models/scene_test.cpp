// Scene files against the C++ builders: the thesis's seven tests ship as models/scenes/*.json,
// and each must declare the same parameters as its named model and give the identical DAE and
// the identical history, bit for bit, at the defaults and under --set. Also the expression
// language of scene values.
#include "models/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "flexframe/components/fe_body.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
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

/// The thesis beam's FE files (4 elements) and a scene that clamps them as an FeBody with a tip
/// load, the folder given relative to the scene file.
std::string fe_scene(const std::string& dir, const std::string& body_params) {
  std::filesystem::remove_all(dir);
  BeamSpec b;
  b.nelm = 4;
  write_fe_model(beam_fe_model(b), dir + "/beam-fe");
  const std::string path = dir + "/fe.json";
  std::ofstream(path) << R"({"flexframe_scene": 1, "name": "FeScene",
  "components": [
    {"name": "world", "type": "World", "params": {"g": [0, 0, 0]}},
    {"name": "clamp", "type": "Fixed"},
    {"name": "body", "type": "FeBody", "params": )"
                      << body_params << R"(},
    {"name": "load", "type": "WorldForce", "params": {"force": [0, 1000, 0]}}],
  "connections": [["clamp.frame_b", "body.frame_a"], ["body.frame_b", "load.frame_b"]]})";
  return path;
}

TEST(FeBodyScene, GivesTheIdenticalHistoryAsTheCppFeBody) {
  const std::string dir = ::testing::TempDir() + "scene_test_fe";
  const std::string path =
      fe_scene(dir, R"({"folder": "beam-fe", "damping": {"alpha2": 1e-4}, "modes": 3})");
  const ModelSpec scene = load_scene(path);
  const auto from_scene = build_model(scene, resolve_params(scene, {}));
  Model m;
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  FeBody::Params fp;
  fp.folder = dir + "/beam-fe";
  fp.damping.alpha2 = 1e-4;
  fp.modes = 3;
  auto& body = m.add<FeBody>("body", fp);
  auto& load = m.add<WorldForce>(
      "load", WorldForce::Params{{TimeFunction::constant(0.0), TimeFunction::constant(1000.0),
                                  TimeFunction::constant(0.0)}});
  (void)world;
  m.connect(clamp.frame_b, body.frame_a);
  m.connect(body.frame_b, load.frame_b);
  const Dae a = assemble(*from_scene, "FeScene"), b = assemble(m, "FeScene");
  ASSERT_EQ(a.variable_names(), b.variable_names());
  SolverOptions o;
  o.t_end = 0.005;
  o.dt_out = 0.001;
  const auto ra = test::simulate_into_memory(a, o), rb = test::simulate_into_memory(b, o);
  ASSERT_EQ(ra.y.size(), rb.y.size());
  for (std::size_t k = 0; k < ra.y.size(); ++k) ASSERT_EQ(ra.y[k], rb.y[k]) << "output " << k;
}

TEST(FeBodyScene, AMissingFolderOrABadValueIsAnErrorAtItsPath) {
  const std::string dir = ::testing::TempDir() + "scene_test_fe_bad";
  auto error = [](const std::string& path) {
    try {
      const ModelSpec s = load_scene(path);
      (void)build_model(s, resolve_params(s, {}));
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(fe_scene(dir, "{}")).find("/components/2/params/folder: must be given"),
            std::string::npos);
  EXPECT_NE(error(fe_scene(dir, R"({"folder": "beam-fe", "modes": -3})"))
                .find("/components/2/params/modes: must be a whole number"),
            std::string::npos);
  EXPECT_NE(error(fe_scene(dir, R"({"folder": "no-such-folder"})")).find("no-such-folder"),
            std::string::npos);
}

}  // namespace
}  // namespace flexframe
