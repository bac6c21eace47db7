// Scene files on the command line: they run like named models, --set reaches their parameters,
// and a malformed scene (wrong type, unknown component, missing connection, bad value, broken
// JSON, duplicate keys, values out of physical range, escape sequences, deep nesting, special
// files) gives one line naming the file and the JSON path, exit status 2, and no result file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"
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

/// Whether `s` holds nothing a terminal would take for a control sequence: no control
/// character but line ends, nothing but valid UTF-8.
bool terminal_safe(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return printable(s, s.size()) == s;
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
      {"bad value", "\"m\": 1", "\"m\": -1",
       "/components/2/params/m: must be a finite number from 1e-09 to 1e+06 [kg], got -1"},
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
       "/components/2/params/r_CM/1: an expression nested more than 64 deep"},
      {"JSON nested deep", "\"start\": 0.5",
       "\"start\": " + std::string(100000, '[') + std::string(100000, ']'),
       "/0/0: nested more than 64 deep; a scene nests at most 7 deep"},
      {"a key given twice", "\"start\": 0.5", "\"start\": 1e308, \"start\": 0.5",
       "/components/1/params: the key 'start' is given twice"},
      {"a start of 1e308 rad", "\"start\": 0.5", "\"start\": 1e308",
       "/components/1/params/start: must be a finite number from -1000 to 1000 [rad], got 1e+308"},
      {"a mass of 1e308 kg", "\"m\": 1", "\"m\": 1e308",
       "/components/2/params/m: must be a finite number from 1e-09 to 1e+06 [kg], got 1e+308"},
      {"a start and a motion", "\"start\": 0.5",
       "\"start\": 0.5, \"motion\": {\"ramp\": {\"height\": 1, \"duration\": 1}}",
       "/components/1/params/start: has no effect with a prescribed motion"},
      {"a component name with an escape sequence", "\"name\": \"rev\"",
       "\"name\": \"r\\u001b[2J\\u009bev\"",
       "/components/1/name: must be an identifier (letters, digits, _; not starting with a digit; "
       "at most 200 bytes): it begins the component's output names, got 'r\\x1b[2J\\u009bev'"},
      {"an escape sequence in an unknown key", "\"start\": 0.5", "\"\\u001b]0;x\\u0007\": 0.5",
       "/components/1/params/\\x1b]0;x\\x07: unknown key '\\x1b]0;x\\x07' of Revolute's"},
      {"an empty output pattern", "[\"rev.phi\", \"rev.w\"]", "[\"\"]",
       "/outputs/0: must be a name pattern of 1 to 200 bytes"},
      {"a fixed step under IDA", "\"t_end\": 1.0", "\"t_end\": 1.0, \"dt\": 1e-3",
       "/solver/dt: applies to the fixed-step methods only"},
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
    EXPECT_TRUE(terminal_safe(o.err)) << o.err;
    EXPECT_FALSE(std::ifstream(csv).good());
    EXPECT_FALSE(std::ifstream(incomplete_path(csv)).good());
  }
}

// A small stack for the command: 128 KiB holds a run of kPendulum (64 KiB does not). Under
// AddressSanitizer every frame carries redzones several times its size: four times the room.
#if defined(__SANITIZE_ADDRESS__)
const std::string kSmallStack = "ulimit -s 512; ";
#else
const std::string kSmallStack = "ulimit -s 128; ";
#endif

TEST(SceneCli, ADeepSceneOnASmallStackIsRefusedNotACrash) {
  const std::string csv = test::scratch(".csv");
  // the pendulum itself runs on that stack
  EXPECT_EQ(
      test::run_cli("run " + write_scene(kPendulum) + " --out " + csv, 60, kSmallStack).status, 0);
  // 199 levels of parentheses: within the former bound of 200, which recursed ~0.7 KiB a level
  const std::string deep = "\"" + std::string(198, '(') + "L" + std::string(198, ')') + "\"";
  const test::CliOutput e =
      test::run_cli("run " + broken("\"-L\"", deep) + " --out " + csv, 60, kSmallStack);
  EXPECT_EQ(e.status, 2) << e.err;
  EXPECT_THAT(e.err,
              HasSubstr("/components/2/params/r_CM/1: an expression nested more than 64 deep"));
  // and JSON nested 100000 deep, which nlohmann's ordered objects copy recursively
  const test::CliOutput j =
      test::run_cli("params " + broken("\"start\": 0.5", "\"start\": " + std::string(100000, '[') +
                                                             std::string(100000, ']')),
                    60, kSmallStack);
  EXPECT_EQ(j.status, 2) << j.err;
  EXPECT_THAT(j.err, HasSubstr(": nested more than 64 deep"));
}

TEST(SceneCli, ParamsShowsTheScenesTextEscaped) {
  // an OSC title sequence ended by a bell, and CSI as its C1 byte: in the description, a unit, a
  // parameter's doc
  const std::string esc = R"(\u001b]0;owned\u0007\u009b2J)";
  std::string scene = kPendulum;
  scene.replace(scene.find("\"name\": \"ScenePendulum\","), 24,
                "\"name\": \"ScenePendulum\", \"description\": \"d" + esc + "\",");
  scene.replace(scene.find("\"unit\": \"m\""), 11, "\"unit\": \"" + esc + "\"");
  scene.replace(scene.find("\"doc\": \"length\""), 15, "\"doc\": \"" + esc + "\"");
  const test::CliOutput p = test::run_cli("params " + write_scene(scene));
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(p.out.find('\x1b'), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find('\x07'), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find("\xc2\x9b"), std::string::npos) << p.out;
  EXPECT_THAT(p.out, AllOf(HasSubstr("ScenePendulum: d\\x1b]0;owned\\x07\\u009b2J"),
                           HasSubstr("\\x1b]0;owned\\x07\\u009b2J")));
}

TEST(SceneCli, AFifoALargeFileAndASymlinkAreTreatedAsFilesAre) {
  // a FIFO that nobody writes to: refused at once, not waited on (the timeout would say 124)
  const std::string fifo = test::scratch(".fifo.json");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const test::CliOutput f = test::run_cli("run " + fifo, 20);
  EXPECT_EQ(f.status, 2) << f.err;
  EXPECT_THAT(f.err, HasSubstr(fifo + ": cannot read the scene file: not a regular file (a FIFO)"));
  // a symlink to a scene is the scene
  const std::string target = write_scene(kPendulum), link = test::scratch(".link.json");
  std::filesystem::remove(link);
  std::filesystem::create_symlink(target, link);
  const test::CliOutput s = test::run_cli("params " + link);
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_THAT(s.out, HasSubstr("ScenePendulum"));
  // beyond 16 MiB: refused before it is parsed
  const std::string big = test::scratch(".big.json");
  std::ofstream(big) << kPendulum << std::string(16u << 20, ' ');
  const test::CliOutput b = test::run_cli("params " + big);
  EXPECT_EQ(b.status, 2) << b.err;
  EXPECT_THAT(b.err, HasSubstr(big + ": cannot read the scene file: larger than 16 MiB"));
  std::filesystem::remove(big);
}

}  // namespace
}  // namespace flexframe
