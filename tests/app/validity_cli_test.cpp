// tests/app/validity_cli_test.cpp — the command line's validity warnings (Component::
// check_solution, printed once per component and run) and `static --out`, whose row has the
// columns of `run`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

/// How often `what` occurs in `text`.
int occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(ValidityWarning, OneSegmentWarnsOnceOverARun) {
  // the suddenly applied moment swings the tip past 0.1 rad from the first output on: ten rows
  // outside the linear range, one warning
  const std::string csv = test::scratch(".csv");
  const test::CliOutput o =
      test::run_cli("run EndMomentBeam --t-end 0.01 --vars 'beam.theta_b[3]' --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(occurrences(o.err, "warning:"), 1) << o.err;
  EXPECT_THAT(o.err, AllOf(HasSubstr("warning: beam: elastic rotation"),
                           HasSubstr("between frame_a and frame_b exceeds 0.1 rad"),
                           HasSubstr("--set segments=n"), HasSubstr("first at t = ")));
  EXPECT_GT(lines(csv).size(), 10u);
}

TEST(ValidityWarning, OneSegmentWarnsOnceAtEquilibriumAndNamesSixteen) {
  const test::CliOutput o = test::run_cli("static EndMomentBeam");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(occurrences(o.err, "warning:"), 1) << o.err;
  // |θ| = π/2 in one segment: 16 segments of π/32 = 0.098 rad each are inside
  EXPECT_THAT(o.err, AllOf(HasSubstr("elastic rotation 1.57 rad"), HasSubstr("n >= 16 here")));
}

TEST(ValidityWarning, SixteenSegmentsDoNotWarn) {
  const test::CliOutput o = test::run_cli("static EndMomentBeam --set segments=16");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, Not(HasSubstr("warning")));
}

TEST(ValidityWarning, SmallDeflectionsDoNotWarn) {
  const test::CliOutput o = test::run_cli("static ForceXZTorqueXZ");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, Not(HasSubstr("warning")));
}

TEST(StaticOut, WritesOneRowWithTheColumnsOfRun) {
  for (const std::string vars : {"", " --vars 'beam.frame_b.*' 'beam.u_b[*]'"}) {
    const std::string run_csv = test::scratch("_run.csv"),
                      static_csv = test::scratch("_static.csv");
    const test::CliOutput r = test::run_cli("run EndMomentBeam --set segments=2 --t-end 0.002" +
                                            vars + " --out " + run_csv);
    ASSERT_EQ(r.status, 0) << r.err;
    const test::CliOutput s =
        test::run_cli("static EndMomentBeam --set segments=2" + vars + " --out " + static_csv);
    ASSERT_EQ(s.status, 0) << s.err;
    const auto run_lines = lines(run_csv), static_lines = lines(static_csv);
    ASSERT_EQ(static_lines.size(), 2u) << vars;  // header and the equilibrium
    ASSERT_GE(run_lines.size(), 2u);
    EXPECT_EQ(static_lines[0], run_lines[0]) << vars;
    EXPECT_EQ(static_lines[1].rfind("0,", 0), 0u) << static_lines[1];  // at t = 0
  }
}

TEST(StaticOut, VarsWithoutOutIsRefused) {
  const test::CliOutput o = test::run_cli("static EndMomentBeam --vars 'beam.u_b[*]'");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("--out"));
}

}  // namespace
}  // namespace flexframe
