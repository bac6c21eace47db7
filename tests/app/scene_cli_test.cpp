// Scene files on the command line: they run like named models, --set reaches their parameters,
// and a malformed scene (wrong type, unknown component, missing connection, bad value, broken
// JSON) gives one line naming the file and the JSON path, exit status 2, and no result file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "flexframe/core/results.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kScenes = std::string(FLEXFRAME_SOURCE_DIR) + "/models/scenes/";

/// A small valid scene: a pendulum of a rigid body on a revolute, in text so that the tests
/// below can break it one way at a time.
const std::string kPendulum = R"({
  "flexframe_scene": 1,
  "name": "ScenePendulum",
  "parameters": {"L": {"value": 1.0, "unit": "m", "doc": "length", "min": 0.001, "max": 100}},
  "components": [
    {"name": "world", "type": "World"},
    {"name": "rev", "type": "Revolute", "params": {"start": 0.5}},
    {"name": "body", "type": "RigidBody", "params": {"m": 1, "r_CM": [0, "-L", 0], "I": [0, 0, 0]}}
  ],
  "connections": [["world.frame_b", "rev.frame_a"], ["rev.frame_b", "body.frame_a"]],
  "outputs": ["rev.phi", "rev.w"],
  "solver": {"t_end": 1.0, "dt_out": 0.5, "rtol": 1e-9, "atol": 1e-11}
})";

std::string write_scene(const std::string& text) {
  const std::string path = test::scratch(".json");
  std::ofstream(path) << text;
  return path;
}

/// kPendulum with `from` replaced by `to` (which must occur).
std::string broken(const std::string& from, const std::string& to) {
  std::string s = kPendulum;
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return write_scene(s.replace(at, from.size(), to));
}

TEST(SceneCli, AScenePendulumRunsWithItsOutputsAndSetReachesItsParameters) {
  const std::string scene = write_scene(kPendulum), csv = test::scratch(".csv");
  const test::CliOutput o = test::run_cli("run " + scene + " --set L=2 --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "time,rev.phi,rev.w");  // the scene's outputs
  // the same pendulum as the named one, whose rod length is L: same first swing
  const std::string named = test::scratch(".named.csv");
  const test::CliOutput n = test::run_cli(
      "run Pendulum --set L=2 --set phi0=28.64788975654116 --t-end 1 --dt-out 0.5 --rtol 1e-9 "
      "--vars rev.phi --out " +
      named);
  ASSERT_EQ(n.status, 0) << n.err;
  auto column = [](const std::string& path, std::size_t col) {
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    std::vector<double> v;
    while (std::getline(f, line)) v.push_back(std::stod(split_csv_line(line).at(col)));
    return v;
  };
  const auto from_scene = column(csv, 1), from_named = column(named, 1);
  ASSERT_EQ(from_scene.size(), 3u);
  ASSERT_EQ(from_named.size(), 3u);
  // the named model's start is 28.6478…° · π/180, 0.5 to within a rounding: 1e-12 rad is far
  // above that and far below any modelling difference
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(from_scene[k], from_named[k], 1e-12);
  const test::CliOutput p = test::run_cli("params " + scene);
  EXPECT_THAT(p.out, AllOf(HasSubstr("L"), HasSubstr("length"), HasSubstr("m")));
  const test::CliOutput s = test::run_cli("structure " + scene);
  EXPECT_EQ(s.status, 0) << s.err;
}

TEST(SceneCli, AScenePathThatIsNotAFileIsAnInputError) {
  const std::string dir = test::scratch(".json");
  std::filesystem::create_directories(dir);
  const test::CliOutput o = test::run_cli("run " + dir);
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_THAT(o.err, HasSubstr(dir + ": cannot read the scene file: not a regular file"));
  const test::CliOutput m = test::run_cli("run " + dir + "-missing.json");
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_THAT(m.err, HasSubstr("no such file"));
}

TEST(SceneCli, TheThesisScenesTakeTheModalChoicesOfTheNamedModels) {
  const std::string scene = kScenes + "ForceXZTorqueXZ.json";
  // the parameter's word auto (-1) reaches the beam's modes, as for the named model
  const test::CliOutput a = test::run_cli("structure " + scene + " --set modes=auto");
  EXPECT_EQ(a.status, 0) << a.err;
  EXPECT_THAT(a.out, HasSubstr("modal"));
  // and mode_tol without modes = auto is refused, as the named model's modal_choice refuses it
  const test::CliOutput t = test::run_cli("structure " + scene + " --set mode_tol=0.01");
  EXPECT_EQ(t.status, 2) << t.err;
  EXPECT_THAT(t.err, HasSubstr("/components/2/params/mode_tol: applies to modes = auto only"));
  EXPECT_EQ(test::run_cli("structure ForceXZTorqueXZ --set mode_tol=0.01").status, 2);
}

TEST(SceneCli, TheShippedThesisScenesRunStaticAndStructure) {
  for (const char* name : {"ForceXZTorqueXZ", "TranslationY"}) {
    const std::string scene = kScenes + name + ".json";
    EXPECT_EQ(test::run_cli("structure " + scene).status, 0) << name;
    const test::CliOutput st = test::run_cli("static " + scene + " --set nelm=2");
    EXPECT_EQ(st.status, 0) << st.err;
    EXPECT_THAT(st.out, HasSubstr("static equilibrium"));
  }
}

struct Malformed {
  const char* what;
  std::string from, to;
  std::string expected;  // the JSON path and what the message says is expected
};

TEST(SceneCli, AMalformedSceneGivesOneLineWithTheJsonPathAndWritesNoResult) {
  const std::vector<Malformed> cases = {
      {"wrong type", "\"start\": 0.5", "\"start\": true",
       "/components/1/params/start: must be a number or an expression"},
      {"unknown component type", "\"type\": \"Revolute\"", "\"type\": \"Revolut\"",
       "/components/1/type: unknown component type 'Revolut'; the types are"},
      {"missing connection", ", [\"rev.frame_b\", \"body.frame_a\"]", "",
       "/connections: rev.frame_b (of /components/1) is not connected"},
      {"bad value", "\"m\": 1", "\"m\": -1", "/components/2/params/m: must be > 0, got -1"},
      {"bad expression", "\"-L\"", "\"-Lx\"", "/components/2/params/r_CM/1: unknown name 'Lx'"},
      {"unknown frame", "\"rev.frame_a\"", "\"rev.frame_c\"",
       "/connections/0/1: 'rev.frame_c' is not a frame of rev (Revolute); its frames are"},
      {"unknown parameter", "\"start\": 0.5", "\"begin\": 0.5",
       "/components/1/params/begin: unknown key 'begin' of Revolute's parameters; it takes"},
      {"vector of two", "[0, \"-L\", 0]", "[0, \"-L\"]",
       "/components/2/params/r_CM: must be an array of 3 numbers, got an array of 2"},
      {"parameter default out of its range", "\"value\": 1.0", "\"value\": 1000",
       "/parameters/L/value: must be a finite number from 0.001 to 100, got 1000"},
      {"broken JSON", "\"components\": [", "\"components\": [[", "not valid JSON: parse error"},
      {"a number beyond double", "\"start\": 0.5", "\"start\": 1e400",
       "not valid JSON: number overflow"},
      {"an expression nested too deep", "\"-L\"",
       "\"" + std::string(100000, '(') + "L" + std::string(100000, ')') + "\"",
       "/components/2/params/r_CM/1: an expression longer than 10000 characters"},
      {"an expression nested deep but short", "\"-L\"",
       "\"" + std::string(300, '(') + "L" + std::string(300, ')') + "\"",
       "/components/2/params/r_CM/1: an expression nested more than 200 deep"},
      {"a name that is a path", "\"name\": \"ScenePendulum\"", "\"name\": \"../escaped\"",
       "/name: must be an identifier"},
      {"a parameter named pi", "\"parameters\": {\"L\"", "\"parameters\": {\"pi\"",
       "/parameters: 'pi' cannot be a parameter's name"},
      {"max_steps not whole", "\"t_end\": 1.0", "\"t_end\": 1.0, \"max_steps\": 2.5",
       "/solver/max_steps: must be a whole number"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string scene = broken(c.from, c.to), csv = test::scratch(".csv");
    std::remove(csv.c_str());
    const test::CliOutput o = test::run_cli("run " + scene + " --out " + csv);
    EXPECT_EQ(o.status, 2) << o.err;
    EXPECT_THAT(o.err, AllOf(HasSubstr(scene + ":"), HasSubstr(c.expected)));
    EXPECT_EQ(o.err.find(scene), o.err.rfind(scene)) << "located once: " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;  // one line
    EXPECT_FALSE(std::ifstream(csv).good());
    EXPECT_FALSE(std::ifstream(incomplete_path(csv)).good());
  }
}

}  // namespace
}  // namespace flexframe
