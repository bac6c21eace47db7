// `flexframe bench wp` and `flexframe bench scaling` end to end, in their --quick forms: the
// files they write, their columns, one row per planned run, failed and over-budget runs marked
// rather than dropped, and errors against the exact reference within what the physics allows.
// Timings are printed by the commands, never checked here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "flexframe/core/results.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

/// A CSV file as rows of named fields.
struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Table read_table(const std::string& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  t.header = split_csv_line(line);
  while (std::getline(in, line)) {
    const auto f = split_csv_line(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < f.size() && i < t.header.size(); ++i) row[t.header[i]] = f[i];
    t.rows.push_back(row);
  }
  return t;
}

bool have_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

/// A fresh scratch folder for the running test.
std::string scratch_dir() {
  const std::string d = test::scratch("_dir");
  std::filesystem::remove_all(d);
  return d;
}

TEST(BenchWp, QuickStudyWritesEveryRunWithErrorsAgainstTheReference) {
  const std::string d = scratch_dir();
  const auto o = test::run_cli("bench wp ForceXZTorqueXZ --quick --repeat 1 --out " + d, 300);
  ASSERT_EQ(o.status, 0) << o.err;
  const Table t = read_table(d + "/wp.csv");
  for (const char* c :
       {"method", "parameter_name", "parameter", "status", "repetitions", "wall_s", "steps",
        "residual_evals", "jacobian_evals", "linear_setups", "output_residual_evals",
        "output_jacobian_evals", "max_tip_error_over_peak"})
    EXPECT_NE(std::find(t.header.begin(), t.header.end(), c), t.header.end()) << c;
  // --quick plans two runs per method: IDA at rtol 1e-4 and 1e-8, genalpha at dt 1e-4 and
  // 1e-5, RK4 at dt 3e-5 and 4e-6
  ASSERT_EQ(t.rows.size(), 6u) << test::slurp(d + "/wp.csv");
  std::map<std::string, int> per_method, ok_per_method;
  int rk4_failed = 0;
  for (const auto& r : t.rows) {
    const std::string& m = r.at("method");
    ++per_method[m];
    const std::string& status = r.at("status");
    EXPECT_THAT(status, AnyOf(StartsWith("ok"), StartsWith("failed: "), StartsWith("skipped: ")));
    if (status == "ok") {
      ++ok_per_method[m];
      EXPECT_EQ(r.at("repetitions"), "1");
      EXPECT_GT(std::stol(r.at("steps")), 0);
      EXPECT_GT(std::stol(r.at("residual_evals")), 0);
      const double e = std::stod(r.at("max_tip_error_over_peak"));
      // every ok run here resolves the first bending mode (41 Hz, 24 ms) with hundreds of steps
      // per period, and the scene is linear (the thesis's port), so the error is the
      // integrator's: a few 1e-3 of the peak at the loosest point (IDA at rtol 1e-4)
      EXPECT_TRUE(std::isfinite(e)) << m << " " << r.at("parameter");
      EXPECT_LT(e, 2e-2) << m << " " << r.at("parameter");
      // at rtol 1e-8 IDA follows the exact reference closely: the global error of a BDF run is
      // a small multiple of rtol times the solution's size, far below 1e-4 of the peak
      if (m == "ida" && std::stod(r.at("parameter")) == 1e-8) {
        EXPECT_LT(e, 1e-4);
      }
    } else {
      EXPECT_EQ(r.at("max_tip_error_over_peak"), "") << status;
    }
    // dt 3e-5 s is above RK4's limit even on the undamped beam (2.57e-5 s,
    // tests/models/fixed_step_test.cpp): it must diverge, and be recorded as failed
    if (m == "rk4" && std::stod(r.at("parameter")) == 3e-5) {
      EXPECT_THAT(status, AllOf(StartsWith("failed: "), HasSubstr("diverged")));
      ++rk4_failed;
    }
  }
  EXPECT_EQ(per_method["ida"], 2);
  EXPECT_EQ(per_method["genalpha"], 2);
  EXPECT_EQ(per_method["rk4"], 2);
  EXPECT_EQ(ok_per_method["ida"], 2);
  EXPECT_EQ(ok_per_method["genalpha"], 2);
  EXPECT_EQ(rk4_failed, 1);
  // 4e-6 s is below RK4's limit with the thesis's damping (4.8e-6 s)
  EXPECT_EQ(ok_per_method["rk4"], 1);
  EXPECT_THAT(o.out, AllOf(HasSubstr("wrote " + d + "/wp.csv"), HasSubstr("genalpha"),
                           HasSubstr("failed: ")));
  if (have_gnuplot()) {
    EXPECT_TRUE(std::filesystem::exists(d + "/wp.svg")) << o.err;
    EXPECT_THAT(test::slurp(d + "/wp.svg"), HasSubstr("<svg"));
  }
}

// Without gnuplot on the PATH the study still writes its table, and says why there is no chart.
TEST(BenchWp, ModesComparesEachChoiceWithTheFullBeamsReference) {
  // --modes: one build per entry, every run measured against the full beam's exact solution,
  // so a modal beam's error cannot fall below its truncation (6 normal modes leave about 1e-4
  // of the peak out over 0.02 s; the full beam at rtol 1e-8 is within 1e-8)
  const std::string d = scratch_dir();
  const auto o = test::run_cli(
      "bench wp ForceXZTorqueXZ --quick --repeat 1 --modes '0, 6,qs' --out " + d, 300);
  ASSERT_EQ(o.status, 0) << o.err;
  const Table t = read_table(d + "/wp.csv");
  ASSERT_EQ(t.rows.size(), 18u);  // 6 runs per build
  std::map<std::string, double> best;
  for (const auto& r : t.rows) {
    if (r.at("status") != "ok") continue;
    const double e = std::stod(r.at("max_tip_error_over_peak"));
    auto it = best.find(r.at("modes"));
    if (it == best.end() || e < it->second) best[r.at("modes")] = e;
  }
  ASSERT_EQ(best.size(), 3u) << test::slurp(d + "/wp.csv");
  EXPECT_LT(best["full beam"], 1e-7);
  EXPECT_GT(best["6 modes"], 1e-6);  // the truncation
  EXPECT_LT(best["6 modes"], 1e-2);
  EXPECT_GT(best["quasi-static"], 1e-7);
  EXPECT_THAT(o.out, HasSubstr("against the exact modal solution of the full FE beam"));
  const auto bad =
      test::run_cli("bench wp ForceXZTorqueXZ --quick --modes 0,auto:x --out " + d, 60);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("--modes: entry 'auto:x' is not auto:TOL"));
}

TEST(BenchWp, WithoutGnuplotSaysSoAndKeepsTheTable) {
  const std::string d = scratch_dir();
  const std::string bin = test::scratch("_bin");
  std::filesystem::create_directories(bin);
  // only `timeout` on the PATH, so the shell that would start gnuplot finds no such command
  const std::string prefix =
      "ln -sf \"$(command -v timeout)\" " + bin + "/timeout && export PATH=" + bin + " && ";
  const auto o =
      test::run_cli("bench wp ForceXZTorqueXZ --quick --repeat 1 --out " + d, 300, prefix);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(std::filesystem::exists(d + "/wp.csv"));
  EXPECT_FALSE(std::filesystem::exists(d + "/wp.svg"));
  EXPECT_THAT(o.err, AllOf(HasSubstr("no chart"), HasSubstr("gnuplot is not installed")));
}

TEST(BenchWp, RefusesWhatItCannotMeasure) {
  const std::string d = scratch_dir();
  // no exact reference for a rigid pendulum: a clear input error, no files
  auto o = test::run_cli("bench wp Pendulum --quick --out " + d);
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_THAT(o.err, HasSubstr("error: "));
  EXPECT_FALSE(std::filesystem::exists(d + "/wp.csv"));
  o = test::run_cli("bench wp ForceXZTorqueXZ --quick --budget nan --out " + d);
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("--budget must be a positive finite number of seconds"));
  EXPECT_EQ(test::run_cli("bench wp ForceXZTorqueXZ --quick --repeat 0 --out " + d).status, 2);
  EXPECT_EQ(test::run_cli("bench wp ForceXZTorqueXZ --quick").status, 2);  // no --out
}

TEST(BenchScaling, QuickWritesBothFamiliesAndTheirSlopes) {
  const std::string d = scratch_dir();
  const auto o = test::run_cli("bench scaling --quick --repeat 1 --out " + d, 300);
  ASSERT_EQ(o.status, 0) << o.err;
  const Table t = read_table(d + "/scaling.csv");
  ASSERT_EQ(t.rows.size(), 4u) << test::slurp(d + "/scaling.csv");
  std::map<std::string, int> per_model;
  for (const auto& r : t.rows) {
    ++per_model[r.at("model")];
    ASSERT_EQ(r.at("status"), "ok") << r.at("model") << " " << r.at("n");
    EXPECT_GT(std::stoi(r.at("unknowns")), 0);
    EXPECT_GT(std::stod(r.at("t_end")), 0.0);
    EXPECT_GT(std::stod(r.at("cpu_per_simulated_s")), 0.0);
    EXPECT_GT(std::stol(r.at("steps")), 0);
  }
  EXPECT_EQ(per_model["ForceXZTorqueXZ"], 2);
  EXPECT_EQ(per_model["BeamChain"], 2);
  // a larger model has more unknowns: the rows are what they say they are
  EXPECT_LT(std::stoi(t.rows[0].at("unknowns")), std::stoi(t.rows[1].at("unknowns")));
  EXPECT_THAT(o.out, AllOf(HasSubstr("ForceXZTorqueXZ: cost ~ nelm^"),
                           HasSubstr("BeamChain: cost ~ k^"), HasSubstr("CPU time")));
  if (have_gnuplot()) {
    EXPECT_TRUE(std::filesystem::exists(d + "/scaling.svg")) << o.err;
  }
}

// A budget no run can meet: every run is kept in the table and marked, none is dropped.
TEST(BenchScaling, RunsOverTheBudgetAreMarkedNotDropped) {
  const std::string d = scratch_dir();
  const auto o = test::run_cli("bench scaling --quick --repeat 1 --budget 1e-4 --out " + d, 120);
  ASSERT_EQ(o.status, 0) << o.err;
  const Table t = read_table(d + "/scaling.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  for (const auto& r : t.rows) {
    EXPECT_THAT(r.at("status"), StartsWith("skipped: budget"));
    EXPECT_EQ(r.at("cpu_per_simulated_s"), "");
  }
}

}  // namespace
}  // namespace flexframe
