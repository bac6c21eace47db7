// Scene files against the C++ builders: the thesis's seven tests ship as models/scenes/*.json,
// and each must declare the same parameters as its named model and give the identical DAE and
// the identical history, bit for bit, at the defaults and under --set. Also the expression
// language of scene values, and scene files written to break the reader: deep nesting on a small
// stack, duplicate keys, values the named models refuse, escape sequences, special files.
#include "models/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "flexframe/components/fe_body.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"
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

TEST_P(ThesisScene, RefusesAtTheEndsOfItsParametersRangesWhatTheNamedModelRefuses) {
  // the scene's value ranges (docs/scene-format.md) are the named models': no value a
  // parameter may take is refused by the scene alone
  const ModelSpec& named = find_model(GetParam());
  const ModelSpec scene = load_scene(scene_path(GetParam()));
  auto outcome = [](const ModelSpec& spec, const test::Params& sets) {
    try {
      (void)build_model(spec, resolve_params(spec, sets));
    } catch (const std::exception& e) {
      return std::string("refused");
    }
    return std::string("built");
  };
  for (const ParamSpec& p : named.params) {
    // the ends, the open one just inside
    const double lo = p.range.lo_open ? std::nextafter(p.range.lo, p.range.hi) : p.range.lo;
    const double hi = p.range.hi;
    for (const double v : {lo, hi}) {
      SCOPED_TRACE(p.name + " = " + exact_text(v));
      EXPECT_EQ(outcome(scene, {{p.name, v}}), outcome(named, {{p.name, v}}));
    }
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

// ---- hostile scene files

using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;

/// A small valid scene (a pendulum whose hinge starts at the parameter phi), in text, so that
/// each test below can break it one way at a time.
const std::string kHinge = R"({"flexframe_scene": 1, "name": "Hostile",
  "parameters": {"phi": 0.5},
  "components": [
    {"name": "world", "type": "World"},
    {"name": "rev", "type": "Revolute", "params": {"start": "phi"}},
    {"name": "body", "type": "RigidBody", "params": {"m": 1, "r_CM": [0, -1, 0], "I": [0, 0, 0]}}],
  "connections": [["world.frame_b", "rev.frame_a"], ["rev.frame_b", "body.frame_a"]]})";

/// `text` with `from` (which must occur) replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

/// A scratch file of the running test: TempDir/scene_test_<test><suffix>.
std::string scratch(const std::string& suffix) {
  return ::testing::TempDir() + "scene_test_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + suffix;
}

std::string write_scene(const std::string& text, const std::string& suffix = ".json") {
  const std::string path = scratch(suffix);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// The message of loading the scene `text` and building it with `sets`, or "no error".
std::string error_of(const std::string& text, const test::Params& sets = {}) {
  try {
    const ModelSpec s = load_scene(write_scene(text));
    (void)build_model(s, resolve_params(s, sets));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

/// The message of loading the file at `path` (not building it), or "no error".
std::string load_error(const std::string& path) {
  try {
    (void)load_scene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

/// Whether `s` can go to a terminal as it is: no control character, nothing but valid UTF-8.
bool terminal_safe(const std::string& s) {
  return printable(s, s.size()) == s;
}

/// Runs `f` on a thread with a stack of `bytes` and waits for it (std::thread cannot choose its
/// stack size).
void on_stack_of(std::size_t bytes, const std::function<void()>& f) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, bytes);
  pthread_t thread;
  auto run = [](void* g) -> void* {
    (*static_cast<const std::function<void()>*>(g))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&thread, &attr, run, const_cast<std::function<void()>*>(&f)), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
}

// A small stack: a tenth of a thread's default 8 MiB would do, 128 KiB is what a worker thread or
// a coroutine may be given. Under AddressSanitizer every frame carries redzones several times its
// own size, so the same walk gets four times the room there.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kSmallStack = 512 * 1024;
#else
constexpr std::size_t kSmallStack = 128 * 1024;
#endif

TEST(HostileScene, AnExpressionNestedBeyond64IsRefusedEvenOnASmallStack) {
  // each level is "(" … ")"; one more passes through the innermost value
  auto nested = [](int levels) {
    return std::string(levels - 1, '(') + "phi" + std::string(levels - 1, ')');
  };
  const std::string deepest =
      replaced(kHinge, "\"start\": \"phi\"", "\"start\": \"" + nested(64) + "\"");
  const std::string too_deep =
      replaced(kHinge, "\"start\": \"phi\"", "\"start\": \"" + nested(200) + "\"");
  // in a child process, so that a stack overflow fails this test and not the whole run
  auto read_both = [&] {
    std::string at_bound;
    std::string beyond;
    on_stack_of(kSmallStack, [&] {
      at_bound = error_of(deepest);
      beyond = error_of(too_deep);
    });
    std::cerr << at_bound << "\n" << beyond << "\n";
    std::exit(0);
  };
  EXPECT_EXIT(read_both(), ::testing::ExitedWithCode(0),
              "no error\n.*/components/1/params/start: an expression nested more than 64 deep");
}

TEST(HostileScene, JsonNestedBeyond64IsRefusedWithItsPath) {
  // the scene is level 1, the components 2, a component 3, its params 4: 60 arrays more make 64
  auto arrays = [](std::size_t n) { return std::string(n, '[') + "0" + std::string(n, ']'); };
  const std::string at_bound =
      error_of(replaced(kHinge, "\"start\": \"phi\"", "\"start\": " + arrays(60)));
  EXPECT_THAT(at_bound, HasSubstr("/components/1/params/start: must be a number"));
  std::string path = "/components/1/params/start";
  for (int k = 0; k < 60; ++k) path += "/0";
  std::string beyond;
  on_stack_of(kSmallStack, [&] {
    beyond = error_of(replaced(kHinge, "\"start\": \"phi\"", "\"start\": " + arrays(100000)));
  });
  EXPECT_THAT(beyond, HasSubstr(path + ": nested more than 64 deep; a scene nests at most 7"));
}

TEST(HostileScene, AnObjectOfMoreThan1000KeysIsRefusedBeforeItsQuadraticParse) {
  // ordered objects search their keys linearly: n keys cost n²/2 comparisons (200000 took a
  // minute); 1000 parameters are read, 1001 are refused
  auto parameters = [](int n) {
    std::string p = "{";
    for (int k = 0; k < n; ++k) p += (k ? ", \"p" : "\"p") + std::to_string(k) + "\": 1";
    return p + ", \"phi\": 0.5}";
  };
  EXPECT_EQ(error_of(replaced(kHinge, "{\"phi\": 0.5}", parameters(999))), "no error");
  EXPECT_THAT(error_of(replaced(kHinge, "{\"phi\": 0.5}", parameters(1000))),
              HasSubstr(".json:/parameters: an object of more than 1000 keys"));
}

TEST(HostileScene, ADuplicateKeyIsRefusedWithItsPathNotSilentlyDropped) {
  EXPECT_THAT(error_of(replaced(kHinge, "\"start\": \"phi\"", "\"start\": 1e308, \"start\": 0")),
              HasSubstr(".json:/components/1/params: the key 'start' is given twice"));
  EXPECT_THAT(
      error_of(replaced(kHinge, "\"name\": \"Hostile\",", "\"name\": \"A\", \"name\": \"B\",")),
      HasSubstr(".json:/: the key 'name' is given twice"));
  EXPECT_THAT(error_of(replaced(kHinge, "{\"phi\": 0.5}", "{\"phi\": 0.5, \"phi\": 2}")),
              HasSubstr(".json:/parameters: the key 'phi' is given twice"));
  // the same key once escaped: the same key, refused as well
  EXPECT_THAT(error_of(replaced(kHinge, "\"m\": 1,", "\"m\": 1, \"\\u006d\": 2,")),
              HasSubstr("/components/2/params: the key 'm' is given twice"));
}

struct Refused {
  std::string component;  // a component at /components/1, in place of the hinge
  std::string expected;   // what the message says, from the parameter's path on
  test::Params sets = {};
};

TEST(HostileScene, ValuesTheNamedModelsRefuseAreRefusedWithTheirRangeAndUnit) {
  const std::string beam =
      R"("type": "DynBeam", "params": {"section": {"rectangle": {"h": 0.05, "w": 0.05}}, )";
  const std::vector<Refused> cases = {
      {R"("type": "Revolute", "params": {"start": 1e308})",
       "start: must be a finite number from -1000 to 1000 [rad], got 1e+308"},
      {R"("type": "Revolute", "params": {"start": "phi*1e300"})",
       "start: must be a finite number from -1000 to 1000 [rad], got 5e+299 from 'phi*1e300'"},
      {R"("type": "Revolute", "params": {"start": "phi"})",
       "start: must be a finite number from -1000 to 1000 [rad], got 1e+300 from 'phi'",
       {{"phi", 1e300}}},
      {R"("type": "Revolute", "params": {"start": "1/0"})",
       "start: must be a finite number from -1000 to 1000 [rad], got inf from '1/0'"},
      {R"("type": "Revolute", "params": {"rate_start": -2e4})",
       "rate_start: must be a finite "
       "number from -10000 to 10000 [rad/s], got -20000"},
      {R"("type": "Revolute", "params": {"d": 1e300})",
       "d: must be a finite number from 0 to 1e+09 [N.m.s/rad]"},
      {R"("type": "Revolute", "params": {"n": [1e300, 0, 0]})",
       "n/0: must be a finite number from -1e+06 to 1e+06, got 1e+300"},
      {R"("type": "Prismatic", "params": {"start": 1e308})",
       "start: must be a finite number from -1000 to 1000 [m], got 1e+308"},
      {R"("type": "Prismatic", "params": {"c": -1})",
       "c: must be a finite number from 0 to 1e+12 [N/m], got -1"},
      {R"("type": "Prismatic", "params": {"motion": {"sine": {"amplitude": 1e4, "freq": 1}}})",
       "motion/sine/amplitude: must be a finite number from -1000 to 1000 [m]"},
      {R"("type": "RigidBody", "params": {"m": 1e308})",
       "m: must be a finite number from 1e-09 to 1e+06 [kg], got 1e+308"},
      {R"("type": "RigidBody", "params": {"I": [1e300, 1, 1]})",
       "I/0: must be a finite number from -1e+06 to 1e+06 [kg.m2]"},
      {R"("type": "RigidBody", "params": {"start": {"v_0": [1e300, 0, 0]}})",
       "start/v_0/0: must be a finite number from -10000 to 10000 [m/s]"},
      {R"("type": "BodyShape", "params": {"r_AB": [0, 1e-300, 1e300]})",
       "r_AB/2: must be a finite number from -1000 to 1000 [m]"},
      {R"("type": "World", "params": {"g": [0, -1e300, 0]})",
       "g/1: must be a finite number from -1000 to 1000 [m/s2]"},
      {R"("type": "Fixed", "params": {"T": {"axis": [0, 0, 1], "angle": 1e300}})",
       "T/angle: must be a finite number from -1000 to 1000 [rad]"},
      {R"("type": "Fixed", "params": {"T": [[1e300, 0, 0], [0, 1, 0], [0, 0, 1]]})",
       "T/0/0: must be a finite number from -1.000000001 to 1.000000001, got 1e+300"},
      {R"("type": "FixedRotation", "params": {"angle": "1e999"})",
       "angle: a number that is out of range (a double holds at most ±1.8e308) at character 1"},
      {R"("type": "WorldForce", "params": {"force": [1e300, 0, 0]})",
       "force/0: must be a finite number from -1e+09 to 1e+09 [N]"},
      {R"("type": "WorldTorque", "params": {"torque": [0, {"sine": {"amplitude": 1, "freq": 1e300}}, 0]})",
       "torque/1/sine/freq: must be a positive finite number at most 1e+06 [Hz]"},
      {R"("type": "FrameForce", "params": {"force": [{"ramp": {"height": 1, "duration": 1e-300}}, 0, 0]})",
       "force/0/ramp/duration: must be a finite number from 1e-09 to 1e+06 [s]"},
      {beam + R"("L": 1e-300})", "L: must be a finite number from 1e-06 to 1000 [m], got 1e-300"},
      {beam + R"("nelm": 3000000000})", "nelm: must be a whole number from 1 to 1000, got 3e+09"},
      {beam + R"("modes": 3000000000})",
       "modes: must be a whole number from 0 to 6000, or auto (-1), got 3e+09"},
      {beam + R"("E": 1e300})", "E: must be a finite number from 1 to 1e+13 [Pa]"},
      {beam + R"("rho": 0})", "rho: must be a finite number from 0.001 to 1e+05 [kg/m3], got 0"},
      {beam + R"("segments": 2.5})", "segments: must be a whole number from 1 to 1000, got 2.5"},
      {beam + R"("damping": {"zeta": 100, "f1": 1, "f2": 2}})",
       "damping/zeta: must be a finite number from 0 to 10, got 100"},
      {beam + R"("q_start": [1e300]})",
       "q_start/0: must be a finite number from -1000 to 1000 [m or rad]"},
      {R"("type": "DynBeam", "params": {"section": {"rectangle": {"h": 1e-300, "w": 0.05}}})",
       "section/rectangle/h: must be a finite number from 1e-06 to 10 [m]"},
      {R"("type": "StiffBeam", "params": {"alpha2": 1e300})",
       "alpha2: must be a finite number from 0 to 1000 [s]"},
  };
  for (const Refused& c : cases) {
    SCOPED_TRACE(c.component);
    const std::string scene =
        replaced(kHinge, R"("type": "Revolute", "params": {"start": "phi"})", c.component);
    EXPECT_THAT(error_of(scene, c.sets), HasSubstr(".json:/components/1/params/" + c.expected));
  }
}

TEST(HostileScene, AJointWithAPrescribedMotionRefusesAStartOrAForceLaw) {
  // the motion sets the coordinate at t = 0 too: a start (or a spring, a drive) would be ignored
  for (const char* key : {"start", "rate_start", "c", "rest", "d", "drive"}) {
    SCOPED_TRACE(key);
    const std::string scene = replaced(
        kHinge, "\"start\": \"phi\"",
        std::string("\"motion\": {\"sine\": {\"amplitude\": 1, \"freq\": 1}}, \"") + key + "\": 1");
    EXPECT_THAT(error_of(scene),
                HasSubstr("/components/1/params/" + std::string(key) +
                          ": has no effect with a prescribed motion: the motion sets the angle"));
  }
  EXPECT_EQ(error_of(replaced(kHinge, "\"start\": \"phi\"",
                              "\"motion\": {\"sine\": {\"amplitude\": 1, \"freq\": 1}}")),
            "no error");
}

TEST(HostileScene, TextFromTheFileIsEscapedInEveryMessageAndListing) {
  // what the file may hold: an escape sequence (\u001b), a C1 control (U+009B, which terminals
  // also read as CSI), a bell
  const std::string esc = R"(\u001b]0;owned\u0007\u009b2J)";
  const ModelSpec s = load_scene(write_scene(replaced(
      replaced(kHinge, "{\"phi\": 0.5}",
               "{\"phi\": {\"value\": 0.5, \"unit\": \"" + esc + "\", \"doc\": \"" + esc + "\"}}"),
      "\"name\": \"Hostile\",", "\"name\": \"Hostile\", \"description\": \"" + esc + "\",")));
  for (const std::string* shown : {&s.description, &s.params[0].unit, &s.params[0].doc}) {
    EXPECT_TRUE(terminal_safe(*shown)) << *shown;
    EXPECT_EQ(*shown, "\\x1b]0;owned\\x07\\u009b2J");
  }
  const std::vector<std::pair<std::string, std::string>> breaks = {
      {"\"name\": \"rev\"", "\"name\": \"r" + esc + "\""},                 // a component's name
      {"\"type\": \"Revolute\"", "\"type\": \"R" + esc + "\""},            // its type
      {"\"start\": \"phi\"", "\"st" + esc + "art\": 1"},                   // an unknown key
      {"\"start\": \"phi\"", "\"start\": \"phi" + esc + "\""},             // an expression
      {"\"start\": \"phi\"", "\"start\": \"" + esc + "\""},                // an expression's start
      {"\"rev.frame_a\"", "\"rev" + esc + ".frame_a\""},                   // a frame
      {"\"name\": \"Hostile\"", "\"name\": \"" + esc + "\""},              // the scene's name
      {"{\"phi\": 0.5}", "{\"p" + esc + "\": 0.5}"},                       // a parameter's name
      {"\"flexframe_scene\": 1", "\"flexframe_scene\": \"" + esc + "\""},  // a wrong type
      {"\"m\": 1", "\"m\": 1, \"" + std::string(5000, 'k') + esc + "\": 1"},  // long and unknown
  };
  for (const auto& [from, to] : breaks) {
    SCOPED_TRACE(to.substr(0, 80));
    const std::string e = error_of(replaced(kHinge, from, to));
    EXPECT_NE(e, "no error");
    EXPECT_TRUE(terminal_safe(e)) << e;
    // shown escaped, or (the long key) by its start
    EXPECT_THAT(e, AnyOf(HasSubstr("\\x1b"), HasSubstr("... (4914 more bytes)")));
    EXPECT_LT(e.size(), 1000u);
  }
  // raw bytes: a C1 control written as UTF-8 is valid JSON, a lone 0xff byte is not; neither
  // reaches the message raw
  for (const std::string& raw : {std::string("\xc2\x9b") + "2J", std::string("\xff\x1b")}) {
    const std::string e =
        error_of(replaced(kHinge, "\"name\": \"rev\"", "\"name\": \"" + raw + "\""));
    EXPECT_NE(e, "no error");
    EXPECT_TRUE(terminal_safe(e)) << e;
  }
}

TEST(HostileScene, NamesThatCannotNameOutputsAreRefusedWhenTheFileIsRead) {
  const std::string longest(200, 'n'), too_long(201, 'n');
  EXPECT_EQ(load_error(
                write_scene(replaced(kHinge, "\"name\": \"rev\"", "\"name\": \"" + longest + "\"")))
                .find("/components/1/name"),
            std::string::npos);
  // load_scene alone refuses them: `params` and every command stop before a build
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"name\": \"rev\"", "\"name\": \"\""},
      {"\"name\": \"rev\"", "\"name\": \"" + too_long + "\""},
      {"\"name\": \"rev\"", "\"name\": \"a.b\""},
      {"\"name\": \"rev\"", "\"name\": \"a b\""},
      {"\"name\": \"rev\"", "\"name\": 7"},
      {"\"name\": \"body\"", "\"name\": \"rev\""},
  };
  for (const auto& [from, to] : cases) {
    SCOPED_TRACE(to);
    EXPECT_THAT(load_error(write_scene(replaced(kHinge, from, to))),
                AllOf(HasSubstr(".json:/components/"), HasSubstr("/name: ")));
  }
  EXPECT_THAT(load_error(write_scene(
                  replaced(kHinge, "\"name\": \"Hostile\"", "\"name\": \"" + too_long + "\""))),
              HasSubstr(".json:/name: must be an identifier"));
  EXPECT_THAT(
      load_error(write_scene(replaced(kHinge, "{\"phi\": 0.5}", "{\"" + too_long + "\": 0.5}"))),
      HasSubstr("cannot be a parameter's name: it must be an identifier"));
  EXPECT_THAT(load_error(write_scene(
                  replaced(kHinge, "\"connections\"", "\"outputs\": [\"\"], \"connections\""))),
              HasSubstr("/outputs/0: must be a name pattern of 1 to 200 bytes"));
}

struct Malformed {
  std::string from, to;  // in kHinge
  std::string expected;
};

TEST(HostileScene, MalformedValuesAreRefusedWithWhatIsExpected) {
  const std::string m = "/components/2/params/m: ";
  const std::vector<Malformed> cases = {
      {"\"m\": 1", "\"m\": null",
       m + "must be a number or an expression of the scene's parameters, got null"},
      {"\"m\": 1", "\"m\": [1]",
       m + "must be a number or an expression of the scene's parameters, got an array"},
      {"\"m\": 1", "\"m\": \"\"", m + "a missing value at character 1 of ''"},
      {"\"m\": 1", "\"m\": \"nan\"", m + "unknown name 'nan'"},
      {"\"m\": 1", "\"m\": \"inf\"", m + "unknown name 'inf'"},
      {"\"m\": 1", "\"m\": \"1e\"", m + "a malformed number (an exponent needs digits)"},
      {"\"m\": 1", "\"m\": \"0x10\"", m + "unexpected 'x' at character 2"},
      {"\"m\": 1", "\"m\": \"1e-400\"", m + "must be a finite number from 1e-09"},
      {"\"I\": [0, 0, 0]", "\"I\": [[0, 0, 0], [0, 0]]",
       "/components/2/params/I: must be 3 rows of 3 numbers or a diagonal, got an array of 2"},
      {"\"I\": [0, 0, 0]", "\"I\": [[0, 0, 0], [0, 0], [0, 0, 0]]",
       "/components/2/params/I/1: must be an array of 3 numbers, got an array of 2"},
      {"[\"rev.frame_b\", \"body.frame_a\"]", "[\"rev.frame_b\", \"body.frame_a\", \"x\"]",
       "/connections/1: must be a pair [\"a.frame\", \"b.frame\"], got an array of 3"},
      {"\"params\": {\"start\": \"phi\"}", "\"params\": [\"start\"]",
       "/components/1/params: must be an object of the component's parameters, got an array"},
      {"\"connections\"", "\"solver\": {\"dt\": 1e-3}, \"connections\"",
       "/solver/dt: applies to the fixed-step methods only"},
      {"\"connections\"", "\"solver\": {\"method\": \"rk4\", \"rho_inf\": 0.5}, \"connections\"",
       "/solver/rho_inf: applies to \"method\": \"genalpha\" only"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.to);
    EXPECT_THAT(error_of(replaced(kHinge, c.from, c.to)), HasSubstr(".json:" + c.expected));
  }
}

TEST(HostileScene, AFileThatIsNotARegularFileOrTooLargeIsRefusedAtOnce) {
  const std::string dir = scratch(".d.json");
  std::filesystem::create_directories(dir);
  EXPECT_THAT(load_error(dir), HasSubstr(dir + ": cannot read the scene file: not a regular file "
                                               "(a directory)"));
  // a FIFO nobody writes to: opening it to read would wait forever
  const std::string fifo = scratch(".fifo.json");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(load_error(fifo), HasSubstr(fifo + ": cannot read the scene file: not a regular file "
                                                 "(a FIFO)"));
  // a symlink is followed
  const std::string target = write_scene(kHinge), link = scratch(".link.json");
  std::filesystem::remove(link);
  std::filesystem::create_symlink(target, link);
  EXPECT_EQ(load_error(link), "no error");
  // 16 MiB is the most: a valid scene padded with blanks to exactly that loads, one byte more not
  const std::size_t limit = 16u << 20;
  std::string padded = kHinge + std::string(limit - kHinge.size(), ' ');
  EXPECT_EQ(load_error(write_scene(padded, ".16MiB.json")), "no error");
  padded += ' ';
  const std::string big = write_scene(padded, ".big.json");
  EXPECT_THAT(load_error(big), HasSubstr(big + ": cannot read the scene file: larger than 16 MiB"));
  EXPECT_THAT(load_error(big + ".missing.json"),
              HasSubstr("cannot read the scene file: no such file"));
  std::filesystem::remove(big);
  std::filesystem::remove(scratch(".16MiB.json"));
}

}  // namespace
}  // namespace flexframe
