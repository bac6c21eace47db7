// The catalogue of bad input: every mistake a user can make on the command line or through the
// C++ API gets a clear error that names the option, parameter or variable and the value, with
// the documented exit status (docs/errors.md), and no run crashes, hangs or loses results.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/components/stiff_beam.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/results.hpp"
#include "tests/app/cli_support.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// exit statuses, docs/errors.md
constexpr int kInput = 2, kSolver = 3, kWrite = 4;

struct CliCase {
  const char* name;                ///< test name
  std::string args;                ///< after `flexframe`
  int status;                      ///< expected exit status
  std::vector<std::string> names;  ///< what the message must name (option, parameter, value)
};

std::ostream& operator<<(std::ostream& os, const CliCase& c) {
  return os << "flexframe " << c.args;
}

class BadCliInput : public ::testing::TestWithParam<CliCase> {};

TEST_P(BadCliInput, FailsWithItsStatusAndNamesWhatIsWrong) {
  const CliCase& c = GetParam();
  const std::string out = test::scratch(".csv");
  // every run writes to its own file, unless the case is about --out
  const std::string args =
      c.args + (c.args.find("--out") == std::string::npos && c.args.rfind("run", 0) == 0
                    ? " --out " + out
                    : "");
  const test::CliOutput o = test::run_cli(args, 120);
  EXPECT_EQ(o.status, c.status) << "flexframe " << args << "\n" << o.err;
  for (const std::string& n : c.names) EXPECT_THAT(o.err, HasSubstr(n)) << "flexframe " << args;
  // a message, on one line, that is not an internal error
  EXPECT_THAT(o.err, AllOf(Not(HasSubstr("internal error")), Not(HasSubstr("terminate"))));
}

const std::string kTmp = ::testing::TempDir();

INSTANTIATE_TEST_SUITE_P(
    Catalogue, BadCliInput,
    ::testing::Values(
        // commands and names
        CliCase{"NoModel", "run", kInput, {"MODEL"}},
        CliCase{"ModelBeforeSubcommand",
                "Pendulum run",
                kInput,
                {"'Pendulum' is not a subcommand", "flexframe run Pendulum"}},
        CliCase{"UnknownSubcommand", "frobnicate", kInput, {"frobnicate", "not a subcommand"}},
        CliCase{"UnknownModel", "run Pendulm", kInput, {"Pendulm", "Pendulum"}},
        CliCase{"UnknownModelParams", "params Nope", kInput, {"Nope", "FreeFall"}},
        CliCase{"UnknownOption", "run Pendulum --frobnicate 3", kInput, {"--frobnicate"}},
        CliCase{
            "UnknownParameter", "run Pendulum --set lenght=2", kInput, {"Pendulum.lenght", "phi0"}},
        CliCase{"SetWithoutValue", "run Pendulum --set L", kInput, {"--set 'L'", "NAME=VALUE"}},
        CliCase{"SetWithoutName", "run Pendulum --set =3", kInput, {"NAME=VALUE"}},
        CliCase{"ParameterNotANumber",
                "run Pendulum --set L=abc",
                kInput,
                {"L", "'abc'", "not a number"}},
        CliCase{"ParameterEmpty", "run Pendulum --set L=", kInput, {"L", "not a number"}},
        CliCase{"ParameterTrailingText", "run Pendulum --set L=1m", kInput, {"L", "'1m'"}},
        CliCase{"ParameterSetTwice",
                "run Pendulum --set L=2 --set L=3",
                kInput,
                {"Pendulum.L", "twice", "2", "3"}},
        // model parameters: finite and in range
        CliCase{"LengthNaN", "run Pendulum --set L=nan", kInput, {"Pendulum.L", "(got nan)"}},
        CliCase{"LengthInf", "run Pendulum --set L=inf", kInput, {"Pendulum.L", "(got inf)"}},
        CliCase{"LengthNegative", "run Pendulum --set L=-1", kInput, {"Pendulum.L", "(got -1)"}},
        CliCase{"LengthZero", "run Pendulum --set L=0", kInput, {"Pendulum.L", "(got 0)"}},
        CliCase{"LengthOverflows", "run Pendulum --set L=1e400", kInput, {"L", "out of range"}},
        CliCase{"LengthSubnormalIsANumberButTooSmall",
                "run Pendulum --set L=1e-320",
                kInput,
                {"Pendulum.L", "1e-320", "from 1e-06"}},
        CliCase{
            "AngleAbsurd", "run Pendulum --set phi0=1e308", kInput, {"Pendulum.phi0", "1e+308"}},
        CliCase{"MassNegative", "run Pendulum --set m=-2", kInput, {"Pendulum.m", "-2"}},
        CliCase{"DampingNegative", "run Pendulum --set d=-1", kInput, {"Pendulum.d", "-1"}},
        CliCase{"CountNotWhole",
                "run PendulumChain --set n=2.5",
                kInput,
                {"PendulumChain.n", "whole", "2.5"}},
        CliCase{"CountZero", "run PendulumChain --set n=0", kInput, {"PendulumChain.n", "0"}},
        CliCase{"ZetaNegative",
                "run ForceXZTorqueXZ --set zeta=-1",
                kInput,
                {"ForceXZTorqueXZ.zeta", "-1"}},
        CliCase{"ZetaNaN",
                "run ForceXZTorqueXZ --set zeta=nan",
                kInput,
                {"ForceXZTorqueXZ.zeta", "nan"}},
        CliCase{"RayleighFrequencyInf",
                "run ForceXZTorqueXZ --set f2=inf",
                kInput,
                {"ForceXZTorqueXZ.f2", "inf"}},
        CliCase{"RayleighFrequenciesReversed",
                "run ForceXZTorqueXZ --set f2=10",
                kInput,
                {"ForceXZTorqueXZ.f2", "greater than f1", "10"}},
        CliCase{"ElementsZero",
                "run ForceXZTorqueXZ --set nelm=0",
                kInput,
                {"ForceXZTorqueXZ.nelm", "0"}},
        CliCase{"SegmentsZero",
                "static EndMomentBeam --set segments=0",
                kInput,
                {"EndMomentBeam.segments", "0"}},
        CliCase{"ElementsBeyondLimit",
                "structure ForceXZTorqueXZ --set nelm=1001",
                kInput,
                {"ForceXZTorqueXZ.nelm", "1001"}},
        CliCase{"LoadScaleAbsurd",
                "run ForceXZTorqueXZ --set scale=1e308",
                kInput,
                {"ForceXZTorqueXZ.scale", "1e+308"}},
        CliCase{"ModulusNegative",
                "run ForceXZTorqueXZ --set E=-7e10",
                kInput,
                {"ForceXZTorqueXZ.E", "-7e+10"}},
        CliCase{"ChainEmpty", "run BeamChain --set k=0", kInput, {"BeamChain.k", "0"}},
        CliCase{"StructureChecksParameters",
                "structure Pendulum --set L=nan",
                kInput,
                {"Pendulum.L", "nan"}},
        // solver options
        CliCase{"EndTimeNaN",
                "run Pendulum --t-end nan",
                kInput,
                {"--t-end must be a positive finite number of seconds, got nan"}},
        CliCase{"EndTimeZero", "run Pendulum --t-end 0", kInput, {"--t-end", "got 0"}},
        CliCase{"EndTimeNegative", "run Pendulum --t-end -1", kInput, {"--t-end", "got -1"}},
        CliCase{"EndTimeNotANumber",
                "run Pendulum --t-end abc",
                kInput,
                {"--t-end", "'abc'", "not a number"}},
        CliCase{"EndTimeTooShortToResolve",
                "run Pendulum --t-end 1e-300",
                kInput,
                {"--t-end", "1e-300", "at least"}},
        CliCase{"EndTimeGivesTooManyRows",
                "run Pendulum --t-end 1e9",
                kInput,
                {"--dt-out", "--max-rows", "1e+11 output rows"}},
        CliCase{"OutputIntervalGivesTooManyRows",
                "run Pendulum --dt-out 1e-9",
                kInput,
                {"--max-rows", "1e+10 output rows"}},
        CliCase{"OutputIntervalInf", "run Pendulum --dt-out inf", kInput, {"--dt-out", "inf"}},
        CliCase{"RelativeToleranceOne", "run Pendulum --rtol 1", kInput, {"--rtol", "got 1"}},
        CliCase{"RelativeToleranceZero", "run Pendulum --rtol 0", kInput, {"--rtol", "got 0"}},
        CliCase{
            "AbsoluteToleranceNegative", "run Pendulum --atol -1", kInput, {"--atol", "got -1"}},
        CliCase{"MaxStepNaN", "run Pendulum --max-step nan", kInput, {"--max-step", "nan"}},
        CliCase{"MaxStepsNotWhole", "run Pendulum --max-steps 1.5", kInput, {"--max-steps", "1.5"}},
        CliCase{"MaxRowsZero", "run Pendulum --max-rows 0", kInput, {"--max-rows", "got 0"}},
        CliCase{
            "VarsMatchNothing", "run Pendulum --vars 'nothing*'", kInput, {"--vars", "nothing*"}},
        CliCase{"StaticTimeNaN", "static Pendulum --time nan", kInput, {"--time", "nan"}},
        // the solver cannot do it, and says what to change
        CliCase{"StepBudgetExhausted",
                "run Pendulum --max-steps 40",
                kSolver,
                {"max_steps = 40", "raise --max-steps"}},
        CliCase{"FreeBodyHasNoEquilibrium",
                "static FreeFall",
                kSolver,
                {"static solve", "no static equilibrium"}},
        // results that cannot be written
        CliCase{"DiskFull",
                "run Pendulum --t-end 0.1 --out /dev/full",
                kWrite,
                {"/dev/full", "No space left on device"}},
        CliCase{"NoSuchFolder",
                "run Pendulum --out /nonexistent-folder/p.csv",
                kWrite,
                {"/nonexistent-folder/p", "No such file or directory"}},
        CliCase{"OutIsAFolder", "run Pendulum --out " + kTmp, kWrite, {"is a folder"}},
        CliCase{"ThesisFolderUnwritable",
                "thesis --out /dev/full/thesis",
                kWrite,
                {"/dev/full/thesis"}}),
    [](const ::testing::TestParamInfo<CliCase>& info) { return std::string(info.param.name); });

// ---- what a user sees when nothing is wrong

TEST(UserSees, ParamsShowsExactValuesWithUnits) {
  const test::CliOutput o = test::run_cli("params ForceXZTorqueXZ");
  ASSERT_EQ(o.status, 0) << o.err;
  // E = 70 GPa and G = 26 GPa, not their first ten characters (7000000000 was ten times too soft)
  EXPECT_THAT(o.out, AllOf(HasSubstr("7e+10"), HasSubstr("2.6e+10"), HasSubstr("Pa"),
                           HasSubstr("0.11771"), Not(HasSubstr("7000000000"))));
}

TEST(UserSees, ListSizesItsNameColumnFromTheLongestName) {
  const test::CliOutput o = test::run_cli("list");
  ASSERT_EQ(o.status, 0);
  EXPECT_THAT(o.out, HasSubstr("ForceXZTorqueXZReversed  "));  // 23 characters, then a gap
}

TEST(UserSees, OutputTimesAreTheGridsDecimalTimes) {
  const std::string csv = test::scratch(".csv");
  ASSERT_EQ(
      test::run_cli("run Pendulum --t-end 0.5 --dt-out 1e-3 --vars rev.phi --out " + csv).status,
      0);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  for (int k = 0; std::getline(in, line); ++k) {
    // k·0.001 with at most three decimals: 0.477, never 0.47700000000000004
    const std::string t = line.substr(0, line.find(','));
    ASSERT_LE(t.size(), 5u) << "row " << k << ": " << t;
    ASSERT_NEAR(std::stod(t), k * 1e-3, 1e-15);
  }
}

// ---- nothing lost, nothing destroyed

/// Writes `text` to `path`.
void put(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(Results, ARunThatFailsBeforeItsFirstRowLeavesTheTargetUntouched) {
  const std::string csv = test::scratch(".csv");
  const std::string earlier = "time,rev.phi\n0,1\n";
  for (const char* bad : {"--rtol 1", "--set L=0", "--t-end nan", "--vars 'x*'"}) {
    put(csv, earlier);
    EXPECT_EQ(test::run_cli(std::string("run Pendulum ") + bad + " --out " + csv).status, kInput)
        << bad;
    EXPECT_EQ(test::slurp(csv), earlier) << bad;
    EXPECT_FALSE(std::ifstream(incomplete_path(csv)).good()) << bad;  // and leaves nothing else
  }
}

TEST(Results, ARunThatFailsMidwayKeepsItsRowsBesideTheEarlierResult) {
  const std::string csv = test::scratch(".csv");
  put(csv, "earlier complete result\n");
  const test::CliOutput o = test::run_cli("run Pendulum --max-steps 40 --dt-out 1e-3 --out " + csv);
  EXPECT_EQ(o.status, kSolver);
  EXPECT_THAT(o.err, AllOf(HasSubstr("kept"), HasSubstr(incomplete_path(csv))));
  EXPECT_EQ(test::slurp(csv), "earlier complete result\n");
  const std::string rows = test::slurp(incomplete_path(csv));
  EXPECT_THAT(rows, HasSubstr("time,"));
  EXPECT_GT(std::count(rows.begin(), rows.end(), '\n'), 2);
  EXPECT_EQ(rows.back(), '\n');  // complete rows only
}

TEST(Results, ASuccessfulRunReplacesTheTargetAndLeavesNoIncompleteFile) {
  const std::string csv = test::scratch(".csv");
  put(csv, "earlier\n");
  ASSERT_EQ(test::run_cli("run Pendulum --t-end 0.1 --out " + csv).status, 0);
  EXPECT_THAT(test::slurp(csv), HasSubstr("rev.phi"));
  EXPECT_FALSE(std::ifstream(incomplete_path(csv)).good());
}

std::size_t lines_in(const std::string& path) {
  const std::string s = test::slurp(path);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Results, AnInterruptedOrHungUpRunFlushesItsRowsAndExitsWith128PlusTheSignal) {
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    const std::string csv = test::scratch(std::to_string(sig) + ".csv");
    const std::string part = incomplete_path(csv);
    std::remove(part.c_str());
    // undamped, so BDF follows the 17 kHz modes: about a minute for 1 s, slow enough to interrupt
    const pid_t pid =
        test::spawn({"run", "ForceXZTorqueXZ", "--set", "zeta=0", "--t-end", "1", "--out", csv},
                    test::scratch(std::to_string(sig) + ".log"));
    ASSERT_GT(pid, 0);
    // rows reach the disk at least once a second while the run goes on: within 10 s, where a
    // buffer of 256 rows took about 20 s to fill
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (lines_in(part) < 3 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const std::size_t before = lines_in(part);
    EXPECT_GE(before, 3u) << "no rows on disk while the run goes on";
    kill(pid, sig);
    const int status = test::wait_for(pid, 60);
    if (status < 0) kill(pid, SIGKILL), test::wait_for(pid, 10);
    EXPECT_EQ(status, 128 + sig);
    const std::string rows = test::slurp(part);
    EXPECT_GE(lines_in(part), before);
    ASSERT_FALSE(rows.empty());
    EXPECT_EQ(rows.back(), '\n');  // the last row is whole
    EXPECT_FALSE(std::ifstream(csv).good());
    EXPECT_THAT(test::slurp(test::scratch(std::to_string(sig) + ".log")), HasSubstr("interrupted"));
  }
}

// Runs under `ulimit -v`; AddressSanitizer reserves terabytes of address space for its shadow
// memory, so the sanitizer run excludes tests named MemoryLimit (.ci/run).
TEST(MemoryLimit, RunningOutOfMemoryNamesTheModelItsSizeAndTheLimit) {
  // a thousand beams of a thousand elements: six million deformation coordinates cannot fit
  // in 300 MB, however lean the assembly
  const test::CliOutput o =
      test::run_cli("structure BeamChain --set k=1000 --set nelm=1000", 120, "ulimit -v 300000; ");
  EXPECT_EQ(o.status, 5) << o.err;
  EXPECT_THAT(o.err, AllOf(HasSubstr("out of memory"), HasSubstr("BeamChain"), HasSubstr("k=1000"),
                           HasSubstr("nelm=1000"), HasSubstr("GiB address space (ulimit -v)")));
}

// ---- the C++ API

/// The message of the ParameterError or ModelError that `f` throws ("" if none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return std::string("ParameterError: ") + e.what();
  } catch (const ModelError& e) {
    return std::string("ModelError: ") + e.what();
  }
  return "";
}

/// Assembles a pendulum whose parts are changed by `edit`.
void pendulum_with(const std::function<void(Revolute::Params&, RigidBody::Params&)>& edit) {
  Model m;
  auto& world = m.add<World>("world");
  Revolute::Params hinge;
  hinge.n = Vec3d(0, 0, 1);
  RigidBody::Params bob;
  bob.mass.m = 1.0;
  bob.mass.r_CM = Vec3d(0, -1, 0);
  bob.mass.I = Mat3d::Zero();
  edit(hinge, bob);
  auto& rev = m.add<Revolute>("rev", hinge);
  auto& body = m.add<RigidBody>("body", bob);
  m.connect(world.frame_b, rev.frame_a);
  m.connect(rev.frame_b, body.frame_a);
  assemble(m, "pendulum");
}

TEST(Api, ComponentParametersAreCheckedAndNamed) {
  using R = Revolute::Params;
  using B = RigidBody::Params;
  EXPECT_THAT(error_of([] { pendulum_with([](R&, B& b) { b.mass.m = NAN; }); }),
              AllOf(HasSubstr("ParameterError"), HasSubstr("body.m"), HasSubstr("nan")));
  EXPECT_THAT(error_of([] { pendulum_with([](R&, B& b) { b.mass.m = -1; }); }),
              AllOf(HasSubstr("body.m"), HasSubstr("-1")));
  EXPECT_THAT(error_of([] { pendulum_with([](R&, B& b) { b.mass.r_CM(1) = INFINITY; }); }),
              AllOf(HasSubstr("body.r_CM[2]"), HasSubstr("inf")));
  EXPECT_THAT(error_of([] { pendulum_with([](R&, B& b) { b.mass.I(0, 1) = NAN; }); }),
              HasSubstr("body.I[1,2]"));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.n = Vec3d::Zero(); }); }),
              AllOf(HasSubstr("rev.n"), HasSubstr("nonzero")));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.n(2) = NAN; }); }),
              HasSubstr("rev.n[3]"));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.axis.start = NAN; }); }),
              AllOf(HasSubstr("rev.phi"), HasSubstr("start value"), HasSubstr("nan")));
  // an absurd start (1e308 rad ended in solver jargon) and a start a prescribed motion ignored
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.axis.start = 1e308; }); }),
              AllOf(HasSubstr("rev.phi"), HasSubstr("within ±1e6 [rad]"), HasSubstr("1e+308")));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.axis.rate_start = -1e7; }); }),
              AllOf(HasSubstr("rev.w"), HasSubstr("[rad/s]")));
  EXPECT_THAT(error_of([] {
                pendulum_with([](R& r, B&) {
                  r.axis.start = 0.5;
                  r.axis.motion = TimeFunction::ramp(1.0, 1.0);
                });
              }),
              AllOf(HasSubstr("rev.phi"), HasSubstr("together with a prescribed motion")));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.axis.d = -1; }); }),
              AllOf(HasSubstr("rev.d"), HasSubstr("-1")));
  EXPECT_THAT(error_of([] { pendulum_with([](R& r, B&) { r.axis.c = INFINITY; }); }),
              HasSubstr("rev.c"));
  EXPECT_THAT(error_of([] { TimeFunction::sine(1.0, NAN); }),
              AllOf(HasSubstr("sine.freq"), HasSubstr("nan")));
  EXPECT_THAT(error_of([] { TimeFunction::ramp(1.0, 0.0); }), HasSubstr("ramp.duration"));
  EXPECT_THAT(error_of([] {
                Model m;
                m.add<World>("world", World::Params{Vec3d(0, NAN, 0)});
                assemble(m, "m");
              }),
              HasSubstr("world.g[2]"));
}

TEST(Api, BeamParametersAreCheckedAndNamed) {
  auto beam = [](const std::function<void(DynBeam::Params&)>& edit) {
    DynBeam::Params p;
    edit(p);
    DynBeam b("beam", p);
  };
  EXPECT_THAT(error_of([&] { beam([](DynBeam::Params& p) { p.beam.L = NAN; }); }),
              AllOf(HasSubstr("beam.beam.L"), HasSubstr("nan")));
  EXPECT_THAT(error_of([&] { beam([](DynBeam::Params& p) { p.beam.nelm = 0; }); }),
              HasSubstr("nelm"));
  EXPECT_THAT(error_of([&] { beam([](DynBeam::Params& p) { p.damping.alpha1 = -1; }); }),
              AllOf(HasSubstr("beam.damping.alpha1"), HasSubstr("-1")));
  EXPECT_THAT(error_of([&] { beam([](DynBeam::Params& p) { p.damping.alpha2 = INFINITY; }); }),
              HasSubstr("beam.damping.alpha2"));
  EXPECT_THAT(error_of([] {
                StiffBeam::Params p;
                p.alpha2 = INFINITY;
                StiffBeam b("stiff", p);
              }),
              AllOf(HasSubstr("stiff.alpha2"), HasSubstr("inf")));
  EXPECT_THAT(error_of([] { RayleighDamping::from_ratio(NAN, 41.0, 700.0); }),
              AllOf(HasSubstr("damping.zeta"), HasSubstr("nan")));
  EXPECT_THAT(error_of([] { RayleighDamping::from_ratio(0.1, 41.0, 20.0); }),
              HasSubstr("damping.f2"));
  EXPECT_THAT(error_of([] {
                Model m;
                m.add<World>("world");
                auto& clamp = m.add<Fixed>("clamp");
                DynBeam::Params p;
                p.q_start = Eigen::VectorXd::Zero(7);
                auto& b = m.add<DynBeam>("beam", p);
                m.connect(clamp.frame_b, b.frame_a);
                assemble(m, "m");
              }),
              AllOf(HasSubstr("beam.q_start"), HasSubstr("30")));
  EXPECT_THAT(error_of([] {
                Model m;
                m.add<World>("world");
                auto& clamp = m.add<Fixed>("clamp");
                DynBeam::Params p;
                p.segments = 0;
                auto& b = m.add<DynBeam>("beam", p);
                m.connect(clamp.frame_b, b.frame_a);
                assemble(m, "m");
              }),
              AllOf(HasSubstr("beam.segments"), HasSubstr("0")));
}

TEST(Api, ModelMistakesAreNamed) {
  EXPECT_THAT(error_of([] {
                Model m;
                m.add<World>("world");
                m.add<World>("world");
              }),
              AllOf(HasSubstr("ModelError"), HasSubstr("world"), HasSubstr("already exists")));
  EXPECT_THAT(error_of([] {
                Model m;
                assemble(m, "empty");
              }),
              HasSubstr("no components"));
  EXPECT_THAT(error_of([] { find_model("Pendulm"); }), HasSubstr("Pendulum"));
  const ModelSpec& spec = find_model("Pendulum");
  EXPECT_THAT(error_of([&] {
                resolve_params(spec, {{"L", 2.0}, {"L", 3.0}});
              }),
              HasSubstr("Pendulum.L: set twice"));
  EXPECT_THAT(error_of([&] {
                resolve_params(spec, {{"L", NAN}});
              }),
              AllOf(HasSubstr("Pendulum.L"), HasSubstr("got nan")));
}

TEST(Api, FindingAnUnknownVariableThrowsAndSuggestsCloseNames) {
  const auto a = test::assemble_named("Pendulum");
  EXPECT_THAT(error_of([&] { a.dae.find("rev.ph"); }),
              AllOf(HasSubstr("ModelError"), HasSubstr("'rev.ph'"), HasSubstr("rev.phi")));
  EXPECT_EQ(a.dae.try_find("no.such.name"), -1);
  EXPECT_GE(a.dae.try_find("rev.phi"), 0);
}

TEST(Api, SolverOptionsAreCheckedAndNamed) {
  const auto a = test::assemble_named("Pendulum");
  auto options = [](const std::function<void(SolverOptions&)>& edit) {
    SolverOptions o;
    edit(o);
    return o;
  };
  auto error_of_run = [&](const SolverOptions& o) {
    return error_of([&] { simulate(a.dae, o, [](double, const double*, const double*) {}); });
  };
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.t_end = NAN; })),
              AllOf(HasSubstr("solver.t_end"), HasSubstr("nan")));
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.dt_out = 0; })),
              HasSubstr("solver.dt_out"));
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.rtol = 2; })),
              HasSubstr("solver.rtol"));
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.atol = INFINITY; })),
              HasSubstr("solver.atol"));
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.max_step = NAN; })),
              HasSubstr("solver.max_step"));
  EXPECT_THAT(error_of_run(options([](SolverOptions& o) { o.dt_out = 1e-9; })),
              AllOf(HasSubstr("max_outputs"), HasSubstr("rows")));
  StaticOptions so;
  so.time = NAN;
  EXPECT_THAT(error_of([&] { solve_static(a.dae, so); }),
              AllOf(HasSubstr("static.time"), HasSubstr("nan")));
}

TEST(Api, AnUnwritableResultFileIsAWriteErrorWithTheReason) {
  try {
    CsvWriter w("/nonexistent-folder/x.csv", {"a"}, {0});
    FAIL() << "no WriteError";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("/nonexistent-folder/x"), HasSubstr("No such file or directory")));
  }
}

}  // namespace
}  // namespace flexframe
