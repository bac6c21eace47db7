// `flexframe sweep`: the grid (app/sweep.hpp) on its own, and the command as a user runs it —
// each run's file equal to `flexframe run` of the same values, the same with one thread or two,
// the summary, failures kept and bad grids refused before anything is written. The sweep under
// mpirun is tests/app/sweep_mpi.sh.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "app/sweep.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/results.hpp"
#include "models/registry.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using test::run_cli;
using test::scratch;
using test::slurp;
using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(SweepGrid, RangesIncludeBothEndsListsKeepWordsAndTheFirstSetVariesSlowest) {
  const ModelSpec& spec = find_model("ForceXZTorqueXZ");
  const auto [name, values] = cli::parse_sweep_set(spec, "E=6e10:8e10:5");
  EXPECT_EQ(name, "E");
  ASSERT_EQ(values.size(), 5u);
  EXPECT_EQ(values.front().value, 6e10);
  EXPECT_EQ(values.back().value, 8e10);
  EXPECT_EQ(values[2].value, 7e10);
  const auto modes = cli::parse_sweep_set(spec, "modes=0,auto,4").second;
  ASSERT_EQ(modes.size(), 3u);
  EXPECT_EQ(modes[1].value, -1.0);  // the word `auto`
  EXPECT_EQ(modes[1].text, "auto");
  const auto grid = cli::sweep_grid(spec, {"E=6e10,7e10", "nelm=2:4:3"});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0][0].second.value, 6e10);
  EXPECT_EQ(grid[0][1].second.value, 2.0);
  EXPECT_EQ(grid[1][1].second.value, 3.0);
  EXPECT_EQ(grid[3][0].second.value, 7e10);
  for (const char* bad : {"E", "E=1:2", "E=1:2:0", "E=1:2:1.5", "E=1,,2", "Q=1", "E=6e10:7e10:1"})
    EXPECT_THROW((void)cli::sweep_grid(spec, {bad}), ParameterError) << bad;
  EXPECT_THROW((void)cli::sweep_grid(spec, {"E=1", "E=2"}), ParameterError);
}

const std::string kGrid =
    "ForceXZTorqueXZ --set E=6e10:8e10:3 --set nelm=2,3 --t-end 0.01 --summary 'beam.u_b[2]'";

/// The rows of a CSV file, each split into its fields.
std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) rows.push_back(split_csv_line(line));
  return rows;
}

TEST(SweepCli, EachRunsFileIsWhatRunWritesForItsValuesAndTheSummaryTablesThem) {
  const std::string dir = scratch("");
  std::filesystem::remove_all(dir);
  const auto o = run_cli("sweep " + kGrid + " --jobs 2 --out " + dir);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, AllOf(HasSubstr("6 runs into " + dir + "/, 1 process × 2 threads"),
                           HasSubstr("wrote " + dir + "/summary.csv and 6 result files")));
  const auto rows = csv_rows(dir + "/summary.csv");
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"run", "E", "nelm", "status", "steps", "file",
                                               "beam.u_b[2] final", "beam.u_b[2] max abs",
                                               "wall time [s]", "rank", "host"}));
  const char* e[3] = {"6e10", "7e10", "8e10"};
  for (int k = 0; k < 6; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k) + 1];
    ASSERT_EQ(r.size(), 11u);
    EXPECT_EQ(r[0], std::to_string(k + 1));
    EXPECT_EQ(std::stod(r[1]), std::stod(e[k / 2]));
    EXPECT_EQ(r[2], k % 2 == 0 ? "2" : "3");
    EXPECT_EQ(r[3], "ok");
    EXPECT_GT(std::stol(r[4]), 0);
    // the file is the one `run` writes for the same values, byte for byte
    const std::string alone = scratch("_alone_" + std::to_string(k) + ".csv");
    ASSERT_EQ(run_cli("run ForceXZTorqueXZ --t-end 0.01 --set E=" + std::string(e[k / 2]) +
                      " --set nelm=" + r[2] + " --out " + alone)
                  .status,
              0);
    EXPECT_EQ(slurp(dir + "/" + r[5]), slurp(alone)) << r[5];
    // the summary's values are the file's: the last row, and the largest magnitude
    const ResultTable t = read_results(alone);
    const std::vector<double>& u = t.columns[static_cast<std::size_t>(t.find("beam.u_b[2]"))];
    double peak = 0.0;
    for (double v : u) peak = std::max(peak, std::abs(v));
    EXPECT_EQ(std::stod(r[6]), u.back());
    EXPECT_EQ(std::stod(r[7]), peak);
  }
  // one thread gives the same files
  const std::string one = scratch("_one");
  std::filesystem::remove_all(one);
  ASSERT_EQ(run_cli("sweep " + kGrid + " --jobs 1 --out " + one).status, 0);
  for (int k = 1; k <= 6; ++k) {
    const std::string f = "/run_00" + std::to_string(k) + ".csv";
    EXPECT_EQ(slurp(one + f), slurp(dir + f)) << f;
  }
}

TEST(SweepCli, FailedRunsAreTabledAndKeptAndTheOthersGoOn) {
  const std::string dir = scratch("");
  std::filesystem::remove_all(dir);
  // over 0.002 s one element takes about 240 steps and thirty about 1200: 600 fail the second
  const auto o =
      run_cli("sweep ForceXZTorqueXZ --set nelm=1,30 --t-end 0.002 --max-steps 600 --out " + dir);
  EXPECT_EQ(o.status, 3) << o.out << o.err;
  EXPECT_THAT(o.err, HasSubstr("1 of 2 runs failed"));
  const auto rows = csv_rows(dir + "/summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][2], "ok");
  EXPECT_THAT(rows[2][2], HasSubstr("solver failed"));
  EXPECT_EQ(rows[2][4], "run_002.incomplete.csv");
  EXPECT_TRUE(std::filesystem::exists(dir + "/run_001.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/run_002.incomplete.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/run_002.csv"));
}

TEST(SweepCli, BadGridsAreRefusedBeforeAnythingIsWritten) {
  const std::string dir = scratch("");
  std::filesystem::remove_all(dir);
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       std::vector<Case>{{"--set E=-1,7e10", "E"},
                         {"--set Q=1:2:3", "has no parameter 'Q'"},
                         {"--set E=1:2", "a range is A:B:N"},
                         {"--set nelm=2,3 --format xls", "--format must be csv or mat"},
                         {"--set nelm=2 --jobs 0", "--jobs must be"}}) {
    const auto o = run_cli("sweep ForceXZTorqueXZ " + c.args + " --out " + dir);
    EXPECT_EQ(o.status, 2) << c.args << "\n" << o.err;
    EXPECT_THAT(o.err, HasSubstr(c.message)) << c.args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(SweepCli, ScenesSweepLikeNamedModelsAndMatFilesByFormat) {
  const std::string dir = scratch("");
  std::filesystem::remove_all(dir);
  const auto o = run_cli("sweep " + std::string(FLEXFRAME_SOURCE_DIR) +
                         "/models/scenes/ForceXZTorqueXZ.json --set nelm=2,3 --t-end 0.005 "
                         "--format mat --out " +
                         dir);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(read_results(dir + "/run_002.mat").rows(), 6u);
}

}  // namespace
}  // namespace flexframe
