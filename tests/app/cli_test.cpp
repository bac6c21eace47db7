// The command line end to end: run, structure, params, and its error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "flexframe/core/results.hpp"
#include "flexframe/version.hpp"
#include "tests/app/cli_support.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

using Output = test::CliOutput;
using test::slurp;

Output flexframe(const std::string& args) {
  return test::run_cli(args);
}

/// Columns `names` of a CSV file, and its time column.
std::map<std::string, std::vector<double>> read_csv(const std::string& path,
                                                    const std::vector<std::string>& names) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto header = split_csv_line(line);
  std::map<std::string, std::vector<double>> out;
  std::vector<std::pair<std::string, std::size_t>> wanted{{"time", 0}};
  for (const auto& n : names) {
    auto it = std::find(header.begin(), header.end(), n);
    EXPECT_NE(it, header.end()) << n;
    if (it != header.end()) wanted.emplace_back(n, it - header.begin());
  }
  while (std::getline(in, line)) {
    const auto f = split_csv_line(line);
    for (const auto& [n, i] : wanted) out[n].push_back(std::stod(f.at(i)));
  }
  return out;
}

const char* kTight = " --set phi0=60 --t-end 5 --rtol 1e-10 --atol 1e-12 --dt-out 1e-3";

TEST(Cli, VersionIsTheLibrarysVersion) {
  // the project's version, from CMake, through <flexframe/version.hpp> into both
  const Output o = flexframe("--version");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.out, std::string("flexframe ") + FLEXFRAME_VERSION_STRING + "\n");
  EXPECT_EQ(std::string(FLEXFRAME_VERSION_STRING), std::to_string(FLEXFRAME_VERSION_MAJOR) + "." +
                                                       std::to_string(FLEXFRAME_VERSION_MINOR) +
                                                       "." +
                                                       std::to_string(FLEXFRAME_VERSION_PATCH));
}

TEST(Cli, RunPendulumGivesTheEllipticPeriod) {
  const std::string csv = ::testing::TempDir() + "cli_pendulum.csv";
  const Output o = flexframe(std::string("run Pendulum") + kTight + " --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("steps"), HasSubstr("Jacobian evaluations")));
  const auto c = read_csv(csv, {"rev.phi", "rev.w", "body.frame_a.r_0[1]"});
  ASSERT_EQ(c.at("time").size(), 5001u);
  const auto crossings =
      test::downward_zero_crossings(c.at("time"), c.at("rev.phi"), c.at("rev.w"));
  ASSERT_GE(crossings.size(), 2u);
  const double T = 4.0 * std::sqrt(1.0 / 9.81) * test::elliptic_K(0.5);  // sin(60°/2) = 0.5
  EXPECT_NEAR((crossings[1] - crossings[0]) / T, 1.0, 1e-6);
}

TEST(Cli, ReversedPendulumHasTheSameHistory) {
  const std::string a = ::testing::TempDir() + "cli_fwd.csv",
                    b = ::testing::TempDir() + "cli_rev.csv";
  ASSERT_EQ(flexframe(std::string("run Pendulum") + kTight + " --out " + a).status, 0);
  ASSERT_EQ(flexframe(std::string("run ReversedPendulum") + kTight + " --out " + b).status, 0);
  const auto pa = read_csv(a, {"rev.phi"}).at("rev.phi"),
             pb = read_csv(b, {"rev.phi"}).at("rev.phi");
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) ASSERT_NEAR(pa[k], pb[k], 1e-9) << "row " << k;
}

TEST(Cli, FastSpinUpOfAStiffenedBeamCompletes) {
  // the thesis's 1 m beam spun up to 200 rad/s in 0.4 s (0.77 of its first bending frequency,
  // 258 rad/s, so it would run without stiffening too): the hub's accelerations and the beam's
  // flows change fast, with every unknown in IDA's Newton test (solver/ida_solver.cpp)
  const std::string csv = test::scratch(".csv");
  const Output o = flexframe(
      "run SpinUpBeam --set L=1 --set h=0.05 --set w=0.05 --set E=7e10 --set G=2.6e10 "
      "--set rho=2700 --set nelm=5 --set Omega=200 --set T=0.4 --set zeta=0.02 --t-end 0.6 "
      "--out " +
      csv);
  ASSERT_EQ(o.status, 0) << o.err;
  const auto c = read_csv(csv, {"hub.w", "beam.u_b[2]"});
  EXPECT_NEAR(c.at("time").back(), 0.6, 1e-12);
  EXPECT_NEAR(c.at("hub.w").back(), 200.0, 1e-9);
  // the hub drags the tip back, most at t = T/2 where θ̈ = 2Ω/T = 1000 rad/s²: nearly the static
  // deflection 11·q0·L⁴/(120·EI) = 17.0 mm under q0 = ρA·θ̈·L (the first period, 24 ms, is short
  // against T; the spin stiffens by 3 % there). Measured 16.5 mm; 10 % allowed
  const std::vector<double>& t = c.at("time");
  const std::vector<double>& v = c.at("beam.u_b[2]");
  const double EI = 7e10 * std::pow(0.05, 4) / 12, q0 = 2700 * 0.05 * 0.05 * 1000.0;
  const double lag = *std::min_element(v.begin(), v.end());
  EXPECT_NEAR(-lag, 11 * q0 / (120 * EI), 0.1 * 11 * q0 / (120 * EI));
  // after T it swings about straight (measured 1e-5 m): well under a tenth of the lag
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 0.4) {
      EXPECT_LT(std::abs(v[k]), 0.1 * std::abs(lag)) << t[k];
    }
}

TEST(Cli, StructureNamesTheStatesAndTheIndex) {
  const Output o = flexframe("structure Pendulum");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("states: rev.phi rev.w"), HasSubstr("structural index: 1"),
                           HasSubstr("BLT blocks")));
}

TEST(Cli, ListAndParams) {
  EXPECT_THAT(flexframe("list").out,
              AllOf(HasSubstr("Pendulum"), HasSubstr("FreeFall"), HasSubstr("SlidingMass")));
  EXPECT_THAT(flexframe("params Pendulum").out, AllOf(HasSubstr("phi0"), HasSubstr("deg")));
}

TEST(Cli, UnknownParameterListsTheValidOnes) {
  const Output o = flexframe("run Pendulum --set lenght=2 --out /dev/null");
  EXPECT_EQ(o.status, 2);  // input error (docs/errors.md)
  EXPECT_THAT(o.err, AllOf(HasSubstr("lenght"), HasSubstr("phi0"), HasSubstr("L")));
}

TEST(Cli, BadValuesAndUnknownModelsAreExplained) {
  EXPECT_THAT(flexframe("run Pendulum --set phi0=abc").err, HasSubstr("not a number"));
  const Output o = flexframe("run Pendulm");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, AllOf(HasSubstr("Pendulm"), HasSubstr("Pendulum")));
  EXPECT_NE(flexframe("run Pendulum --t-end -1").status, 0);
}

TEST(Cli, AutoModesRunAndReportTheModesKept) {
  // the command, shortened in time: the run reports the modes `auto` kept and why
  const Output o =
      flexframe("run ForceXZTorqueXZ --set modes=auto --set mode_tol=1e-3 --t-end 0.002 --out " +
                test::scratch(".csv"));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(
      o.out, AllOf(HasSubstr("beam: modal, 6 static modes of frame_b + "),
                   HasSubstr("modes = auto, mode_tol 0.001: static correction"), HasSubstr(" Hz")));
  const Output bad = flexframe("structure ForceXZTorqueXZ --set modes=automatic");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, AllOf(HasSubstr("--set modes: VALUE 'automatic'"), HasSubstr("(nor auto)")));
  EXPECT_THAT(flexframe("params ForceXZTorqueXZ").out,
              AllOf(HasSubstr("auto = -1"), HasSubstr("f_max"), HasSubstr("mode_tol")));
}

TEST(Cli, LoopModelsShowTheirCutAndTheirFrequencies) {
  const Output s = flexframe("structure FlexibleSliderCrank");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_THAT(s.out, AllOf(HasSubstr("cut at slide.frame_b"), HasSubstr("der(slide.s)"),
                           HasSubstr("structural index: 1")));
  // the first clamped–clamped bending pair at (4.7300)²/(2π·L²)·√(E·I/(ρ·A)) = 261.70 Hz
  const Output m = flexframe("modes ClampedClampedBeam --set nelm=20 --set zeta=0 --count 3");
  ASSERT_EQ(m.status, 0) << m.err;
  const auto at = m.out.find("     1  ");
  ASSERT_NE(at, std::string::npos) << m.out;
  EXPECT_NEAR(std::stod(m.out.substr(at + 8)), 261.70, 0.01) << m.out;
  // mid-span must be a node; a count is a whole number
  const Output odd = flexframe("static ClampedClampedBeam --set nelm=5");
  EXPECT_EQ(odd.status, 2);
  EXPECT_THAT(odd.err, AllOf(HasSubstr("nelm"), HasSubstr("even")));
  EXPECT_EQ(flexframe("modes ClampedClampedBeam --count 2.5").status, 2);
  // a four-bar whose links cannot meet at the crank angle asked for
  const Output apart = flexframe("structure RigidFourBar --set a=0.1 --set c=0.2");
  EXPECT_EQ(apart.status, 2);
  EXPECT_THAT(apart.err, AllOf(HasSubstr("theta0"), HasSubstr("cannot meet")));
}

TEST(Cli, AMasslessBeamWithALoadAloneSaysWhatItDifferentiated) {
  const Output s = flexframe("structure StiffBeamTipLoad");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_THAT(s.out, AllOf(HasSubstr("massless form (nothing with mass beyond frame_b)"),
                           HasSubstr("der(der(elastic))"), HasSubstr("der(beam.frame_b.f[1])"),
                           HasSubstr("structural index: 1")));
  // no states: `static` says how to see the unknowns instead of printing nothing
  const Output st = flexframe("static StiffBeamTipLoad --set f=0");
  ASSERT_EQ(st.status, 0) << st.err;
  EXPECT_THAT(st.out, HasSubstr("no states to show: --out"));
}

TEST(Cli, StaticSolveOfADampedPendulum) {
  const Output o = flexframe("static Pendulum --set phi0=30 --set d=1");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto at = o.out.find("rev.phi = ");
  ASSERT_NE(at, std::string::npos) << o.out;
  EXPECT_NEAR(std::stod(o.out.substr(at + 10)), 0.0, 1e-9);  // hangs straight down
}

TEST(Cli, FailedRunKeepsItsRowsAndSaysWhereItFailed) {
  const std::string csv = ::testing::TempDir() + "cli_failed.csv";
  std::remove(csv.c_str());
  const Output o = flexframe("run Pendulum --max-steps 40 --dt-out 1e-3 --out " + csv);
  EXPECT_EQ(o.status, 3);  // solver failure
  EXPECT_THAT(o.err, AllOf(HasSubstr("IDA stopped at t ="), HasSubstr("max_steps = 40"),
                           HasSubstr("--max-steps"), HasSubstr("kept")));
  // the rows before the failure are on disk, under a name that says they are not all
  const auto c = read_csv(incomplete_path(csv), {"rev.phi"});
  EXPECT_GT(c.at("time").size(), 1u);
  EXPECT_FALSE(std::ifstream(csv).good());
}

TEST(Cli, VarsSelectsColumns) {
  const std::string csv = ::testing::TempDir() + "cli_vars.csv";
  ASSERT_EQ(
      flexframe("run Pendulum --t-end 0.1 --vars rev.phi 'rev.t*' 'body.frame_a.r_0[*]' --out " +
                csv)
          .status,
      0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "time,rev.phi,rev.tau,body.frame_a.r_0[1],body.frame_a.r_0[2],body.frame_a.r_0[3]");
  EXPECT_THAT(flexframe("run Pendulum --vars 'nothing*'").err, HasSubstr("matches no variable"));
  // the hint names this model's own variables, and a comma-separated list is called out
  const std::string beam = flexframe("run ForceXZTorqueXZ --vars 'beam.E_*,x'").err;
  EXPECT_THAT(beam, HasSubstr("separated by spaces"));
  EXPECT_THAT(beam, HasSubstr(".frame_b.r_0[1]"));
  EXPECT_THAT(beam, Not(HasSubstr("rev.phi")));
}

TEST(Cli, ReferenceWritesTheColumnsAndTimesOfRun) {
  const std::string run = ::testing::TempDir() + "cli_ref_run.csv",
                    ref = ::testing::TempDir() + "cli_ref.csv";
  const std::string grid = " --t-end 0.02 --dt-out 1e-3 --out ";
  ASSERT_EQ(flexframe("run ForceXZTorqueXZ" + grid + run).status, 0);
  const Output r = flexframe("reference ForceXZTorqueXZ" + grid + ref);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("over-damped"));
  // every column of the reference is one of run's, in run's order, after `time`
  auto header = [](const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    return split_csv_line(line);
  };
  const auto h_run = header(run), h_ref = header(ref);
  ASSERT_GT(h_ref.size(), 1u);
  EXPECT_EQ(h_ref.front(), "time");
  std::size_t at = 0;
  for (const std::string& n : h_ref) {
    const auto it = std::find(h_run.begin() + static_cast<long>(at), h_run.end(), n);
    EXPECT_NE(it, h_run.end()) << n << " is not a column of run, or out of its order";
    if (it != h_run.end()) at = static_cast<std::size_t>(it - h_run.begin());
  }
  const std::vector<std::string> tip = {"beam.u_b[2]", "beam.u_b[3]", "beam.theta_b[1]"};
  auto a = read_csv(run, tip), b = read_csv(ref, tip);
  EXPECT_EQ(a["time"], b["time"]);
  double worst = 0.0, peak = 0.0;
  for (const std::string& n : tip)
    for (std::size_t k = 0; k < a[n].size() && k < b[n].size(); ++k) {
      worst = std::max(worst, std::abs(a[n][k] - b[n][k]));
      peak = std::max(peak, std::abs(b[n][k]));
    }
  // the model is linear here (tests/models/modal_reference_test.cpp): what differs is IDA's
  // global error at the model's default rtol 1e-7, of order rtol and well below 100·rtol
  EXPECT_LT(worst, 1e-5 * peak);
  const Output bad = flexframe("reference Pendulum --out " + ref);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("no flexible body"));
}

TEST(Cli, ThesisPrintsTheTablesAndDrawsTheFigures) {
  const std::string dir = ::testing::TempDir() + "cli_thesis";
  const Output o = flexframe("thesis --out " + dir);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("Table 4 first amplitude"), HasSubstr("Table 5 steady state"),
                           HasSubstr("Table 6"), HasSubstr("12 SVG figures")));
  EXPECT_THAT(slurp(dir + "/fig10_ForceXZTorqueXZ_translation.svg"), HasSubstr("<svg"));
  // the published values as reference points beside flexframe's curves
  EXPECT_THAT(slurp(dir + "/fig10_ForceXZTorqueXZ_translation.svg"),
              AllOf(HasSubstr("Dymola, table 4"), HasSubstr("Abaqus, table 4")));
  EXPECT_THAT(slurp(dir + "/fig11_ForceYGTorqueY_rotation.svg"),
              AllOf(HasSubstr("Dymola, table 5"), HasSubstr("Abaqus, table 5")));
  EXPECT_THAT(slurp(dir + "/fig14_TranslationY_local.svg"), HasSubstr("Abaqus, table 6"));
  EXPECT_THAT(slurp(dir + "/ForceYGTorqueY.csv"), HasSubstr("beam.u_b[2]"));
}

/// `flexframe <args>` with stdout and stderr on a pseudo-terminal (util-linux `script`), as a
/// user at a terminal sees them: everything the program printed, in order.
std::string on_a_terminal(const std::string& args) {
  const std::string out = test::scratch(".tty");
  const std::string cmd =
      "script -qec '" + std::string(FLEXFRAME_EXE) + " " + args + "' /dev/null > " + out + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return test::slurp(out);
}

// FreeBeam is undamped, and its full beam's axial modes make a 0.4 s run take about two seconds
constexpr const char* kSlowRun = "run FreeBeam --t-end 0.4 --out /dev/null";

TEST(CliProgress, ALongRunOnATerminalShowsTimeStepsAndEtaAndQuietTurnsItOff) {
  const std::string seen = on_a_terminal(kSlowRun);
  ASSERT_THAT(seen, HasSubstr("wall time"));  // the run finished
  const std::size_t wall = seen.find("wall time ");
  ASSERT_GT(std::stod(seen.substr(wall + 10)), 1.0) << "the run must take over a second";
  EXPECT_THAT(seen, AllOf(HasSubstr("\r\033[Kt = "), HasSubstr(" s of 0.4 s ("),
                          HasSubstr(" steps, "), HasSubstr("ETA ")));
  EXPECT_THAT(seen, HasSubstr("\r\033[K"));  // and the line is cleared before the summary
  const std::string quiet = on_a_terminal(std::string(kSlowRun) + " --quiet");
  EXPECT_THAT(quiet, HasSubstr("wall time"));
  EXPECT_THAT(quiet, Not(HasSubstr("ETA")));
}

TEST(CliProgress, NoProgressWhenStderrIsNotATerminal) {
  const Output o = flexframe(kSlowRun);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, Not(HasSubstr("ETA")));
}

TEST(CliWarnings, AnUndampedBeamWarnsOnceAndNamesTheRemediesThisModelOffers) {
  const Output o = flexframe("run FreeBeam --t-end 0.001 --out /dev/null");
  ASSERT_EQ(o.status, 0) << o.err;
  const std::string w = "warning: beam has no damping";
  ASSERT_THAT(o.err, HasSubstr(w));
  EXPECT_EQ(o.err.find(w), o.err.rfind(w));  // once
  EXPECT_THAT(o.err, AllOf(HasSubstr("--set zeta=0.01"), HasSubstr("--method genalpha")));
  // a damped beam does not warn, nor does generalized-α (rho_inf < 1 damps the highest modes)
  for (const char* quiet : {"run ForceXZTorqueXZ --t-end 0.001 --out /dev/null",
                            "run FreeBeam --t-end 0.001 --method genalpha --dt 1e-5 "
                            "--out /dev/null"}) {
    const Output q = flexframe(quiet);
    ASSERT_EQ(q.status, 0) << q.err;
    EXPECT_THAT(q.err, Not(HasSubstr("no damping"))) << quiet;
  }
}

}  // namespace
}  // namespace flexframe
