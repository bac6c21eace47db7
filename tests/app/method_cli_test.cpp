// `flexframe run --method ida|genalpha|rk4 --dt H --rho-inf R` end to end: the options in the
// help, generalized-α against IDA on the thesis beam, and the messages of bad options and of a
// diverging explicit run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "flexframe/core/results.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

/// The data rows of a CSV file (the header dropped).
std::vector<std::vector<double>> rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> out;
  while (std::getline(in, line)) {
    std::vector<double> r;
    for (const auto& f : split_csv_line(line)) r.push_back(std::stod(f));
    out.push_back(r);
  }
  return out;
}

TEST(MethodCli, HelpShowsTheMethodOptions) {
  const auto o = test::run_cli("run --help");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("--method"), HasSubstr("genalpha"), HasSubstr("rk4"),
                           HasSubstr("--dt"), HasSubstr("--rho-inf")));
}

// The brief's must-hold: at default options, generalized-α at dt = 1e-4 s follows IDA's tip
// history within 1 % of the peak tip displacement, on the same output grid. (Both are second
// order or better at ω1·h ≈ 0.026 for the first bending mode; what differs is mainly the
// damping ρ∞ = 0.9 adds to the modes above 1/dt, which the thesis's damping already removes.)
TEST(MethodCli, GenalphaFollowsIdaOnTheThesisBeam) {
  const std::string vars = " --vars 'beam.frame_b.r_0[*]' --out ";
  const std::string ida = test::scratch("_ida.csv"), ga = test::scratch("_ga.csv");
  const auto a = test::run_cli("run ForceXZTorqueXZ" + vars + ida, 300);
  ASSERT_EQ(a.status, 0) << a.err;
  const auto g = test::run_cli("run ForceXZTorqueXZ --method genalpha --dt 1e-4" + vars + ga, 300);
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_THAT(g.out, HasSubstr("genalpha, dt 0.0001 s, rho_inf 0.9"));
  const auto ri = rows(ida), rg = rows(ga);
  ASSERT_EQ(ri.size(), rg.size());
  ASSERT_GT(ri.size(), 2u);
  ASSERT_EQ(ri[0].size(), 4u);  // time and r_0[1..3]
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < ri.size(); ++k) {
    EXPECT_DOUBLE_EQ(ri[k][0], rg[k][0]);
    for (int i = 1; i <= 3; ++i) {
      peak = std::max(peak, std::abs(ri[k][i] - ri[0][i]));
      worst = std::max(worst, std::abs(rg[k][i] - ri[k][i]));
    }
  }
  std::cout << "genalpha tip error " << worst << " m, peak tip displacement " << peak << " m ("
            << worst / peak << ")\n";
  EXPECT_GT(peak, 1e-3);  // the tip does move (tens of mm)
  EXPECT_LT(worst, 1e-2 * peak);
}

TEST(MethodCli, BadMethodOptionsSayWhatTheyMustBe) {
  auto o = test::run_cli("run Pendulum --method euler");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("--method must be ida, genalpha or rk4, got 'euler'"));
  o = test::run_cli("run Pendulum --method genalpha --dt 1");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("solver.dt (--dt): the step of genalpha must be"));
  o = test::run_cli("run Pendulum --method genalpha --rho-inf 2");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("solver.rho_inf (--rho-inf)"));
  o = test::run_cli("run Pendulum --method genalpha --dt abc");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("--dt must be a positive finite number of seconds"));
}

// 1e-4 s is about 30 times RK4's limit on the undamped beam (its stiffest mode is near
// 1e5 rad/s): the run must fail as a solver failure that says why and what to change.
TEST(MethodCli, Rk4AboveItsLimitFailsWithAdvice) {
  const auto o = test::run_cli(
      "run ForceXZTorqueXZ --set zeta=0 --method rk4 --dt 1e-4 --t-end "
      "0.01 --out " +
      test::scratch(".csv"));
  EXPECT_EQ(o.status, 3) << o.err;
  EXPECT_THAT(o.err, AllOf(HasSubstr("rk4 diverged at t = "), HasSubstr("with dt = 0.0001 s"),
                           HasSubstr("2.8/ω_max"), HasSubstr("--method genalpha or ida")));
}

TEST(BenchCli, OverheadPrintsTheRatioAndThatTheTwoRunsAgree) {
  // the model and the bare ODE of its beam, same options; linear with the thesis's port, so their
  // q histories agree to the integration error (rtol 1e-9: a few 1e-8 of max|q|)
  const auto o = test::run_cli(
      "bench overhead ForceXZTorqueXZ --t-end 0.02 --dt-out 1e-3 --rtol 1e-9 --repeat 1");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("bare ODE"), HasSubstr("overhead: "),
                           HasSubstr("x the bare ODE's CPU time")));
  const auto at = o.out.find("q histories apart by ");
  ASSERT_NE(at, std::string::npos) << o.out;
  EXPECT_LT(std::stod(o.out.substr(at + 20)), 1e-6) << o.out;
}

TEST(BenchCli, OverheadRefusesWhatItCannotCompare) {
  const auto o = test::run_cli("bench overhead Pendulum");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("beam"));
  EXPECT_EQ(test::run_cli("bench overhead ForceXZTorqueXZ --repeat 0").status, 2);
}

}  // namespace
}  // namespace flexframe
