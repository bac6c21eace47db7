// `flexframe plot` as a user runs it, on result files written here by hand (known curves), and
// the ticks' one format (app/plot.hpp's axis_ticks) on its own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "app/plot.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using test::run_cli;
using test::scratch;
using test::slurp;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

/// A CSV of y = amplitude·sin(2π·t) and z = 2·y over 0..10 s, 201 rows.
std::string write_sine(const std::string& suffix, double amplitude) {
  const std::string path = scratch(suffix);
  std::ofstream out(path);
  out << "time,body.y,body.z\n";
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.05 * i, y = amplitude * std::sin(2 * M_PI * t);
    out << t << "," << y << "," << 2 * y << "\n";
  }
  return path;
}

/// The tick labels of a gnuplot SVG, in order (y axis first, then x).
std::vector<std::string> tick_labels(const std::string& svg) {
  std::vector<std::string> out;
  const std::string open = "<tspan font-family=\"sans\" >", close = "</tspan>";
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at)) {
    at += open.size();
    out.push_back(svg.substr(at, svg.find(close, at) - at));
  }
  return out;
}

int decimals(const std::string& label) {
  const std::size_t dot = label.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(label.size() - dot - 1);
}

TEST(PlotCli, OneVariableGivesAnSvgWithItsNameAndTicksOfOneFormat) {
  // y spans ±0.0218: '%g'-style labels would mix 0, 0.005 and 0.01
  const std::string csv = write_sine(".csv", 0.0218), svg = scratch(".svg");
  const auto o = run_cli("plot " + csv + " body.y --out " + svg);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("wrote " + svg + " (1 curve from 1 file: body.y)"));
  const std::string text = slurp(svg);
  EXPECT_THAT(text, AllOf(HasSubstr("<svg"), HasSubstr("<text>body.y</text>")));
  const std::vector<std::string> labels = tick_labels(text);
  ASSERT_GE(labels.size(), 8u) << text;
  std::set<int> formats;
  for (const std::string& l : labels) {
    EXPECT_NO_THROW((void)std::stod(l)) << l;
    formats.insert(decimals(l));
  }
  // the time axis (0 .. 10 s in steps of 2) has no decimals, the value axis (steps of 0.005)
  // three
  EXPECT_EQ(formats, (std::set<int>{0, 3})) << ::testing::PrintToString(labels);
}

TEST(PlotCli, MicrometreValuesAreScaledAndTheAxisSaysBy) {
  const std::string csv = write_sine(".csv", 7.6e-6), svg = scratch(".svg");
  const auto o = run_cli("plot " + csv + " body.y --ylabel 'displacement [m]' --out " + svg);
  ASSERT_EQ(o.status, 0) << o.err;
  const std::string text = slurp(svg);
  EXPECT_THAT(text, HasSubstr("displacement [m] ×10⁻⁶"));
  for (const std::string& l : tick_labels(text))
    EXPECT_LE(std::abs(std::stod(l)), 10.0) << "unscaled tick " << l;
}

TEST(PlotCli, VsOverlaysASecondResultDashedOverTheFirst) {
  const std::string a = write_sine("_a.csv", 1.0), b = write_sine("_b.csv", 1.0);
  const std::string svg = scratch(".svg");
  const auto o = run_cli("plot " + a + " 'body.*' --vs " + b + " --out " + svg);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("(4 curves from 2 files: body.y, body.z)"));
  const std::string text = slurp(svg);
  const std::string fa = a.substr(a.rfind('/') + 1), fb = b.substr(b.rfind('/') + 1);
  EXPECT_THAT(text, AllOf(HasSubstr("body.y (" + fa + ")"), HasSubstr("body.z (" + fb + ")")));
  // identical curves: the overlays are dashed, so the solid ones show between their dashes
  EXPECT_THAT(text, HasSubstr("stroke-dasharray"));
}

TEST(PlotCli, ALineBreakInATitleStaysText) {
  // a line break would end gnuplot's command and start one of the title's choosing
  const std::string csv = write_sine(".csv", 1.0), svg = scratch(".svg"), mark = scratch(".ran");
  const auto o = run_cli("plot " + csv + " body.y --out " + svg + " --title 'a\nsystem(\"touch " +
                         mark + "\")'");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_FALSE(std::filesystem::exists(mark));
}

TEST(PlotCli, PngByExtension) {
  const std::string csv = write_sine(".csv", 1.0), png = scratch(".png");
  ASSERT_EQ(run_cli("plot " + csv + " body.z --out " + png).status, 0);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
}

TEST(PlotCli, MatResultsPlotLikeTheirCsv) {
  const std::string csv = scratch(".csv"), mat = scratch(".mat"), svg = scratch(".svg");
  ASSERT_EQ(run_cli("run Pendulum --t-end 1 --out " + csv).status, 0);
  ASSERT_EQ(run_cli("run Pendulum --t-end 1 --out " + mat).status, 0);
  const auto o = run_cli("plot " + mat + " rev.phi --vs " + csv + " --out " + svg);
  EXPECT_EQ(o.status, 0) << o.err;
}

TEST(PlotCli, BadRequestsAreExplained) {
  const std::string csv = write_sine(".csv", 1.0);
  auto o = run_cli("plot " + csv + " body.w --out " + scratch(".svg"));
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, AllOf(HasSubstr("no variable matches 'body.w'"), HasSubstr("body.y")));
  o = run_cli("plot " + csv + " body.y --out " + scratch(".pdf"));
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("a plot is written as .svg or .png"));
  o = run_cli("plot " + scratch(".missing.csv") + " body.y");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("cannot be read"));
  // a file that is not a result
  const std::string other = scratch(".txt");
  std::ofstream(other) << "a,b\n1,2\n";
  o = run_cli("plot " + other + " b");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("header must start with 'time'"));
  // --vs a file without the variable
  const std::string lacking = scratch("_lacking.csv");
  std::ofstream(lacking) << "time,body.q\n0,1\n1,2\n";
  o = run_cli("plot " + csv + " body.y --vs " + lacking + " --out " + scratch(".svg"));
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr(lacking + ": has no variable body.y"));
  EXPECT_THAT(o.err, Not(HasSubstr("internal error")));
}

TEST(AxisTicks, StepsOfOneTwoOrFiveAndDecimalsOfTheStep) {
  AxisTicks t = axis_ticks(0.0, 0.0218);
  EXPECT_DOUBLE_EQ(t.step, 0.005);
  EXPECT_EQ(t.exponent, 0);
  EXPECT_EQ(t.decimals, 3);
  t = axis_ticks(0.0, 1.0);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.decimals, 1);
  t = axis_ticks(-7.6e-6, 7.6e-6);  // shown in 10⁻⁶: steps of 2
  EXPECT_EQ(t.exponent, -6);
  EXPECT_NEAR(t.step, 2e-6, 1e-20);
  EXPECT_EQ(t.decimals, 0);
  EXPECT_EQ(t.factor(), "×10⁻⁶");
  t = axis_ticks(0.0, 25000.0);  // 10³
  EXPECT_EQ(t.exponent, 3);
  EXPECT_EQ(t.factor(), "×10³");
  t = axis_ticks(5.0, 5.0);  // a constant still gets ticks
  EXPECT_GT(t.step, 0.0);
}

TEST(LinePlotScript, ReferencePointsAreDrawnWhereTheyAre) {
  LinePlot p;
  p.out = "x.svg";
  p.curves.push_back({"u_y", {0.0, 0.012, 1.0}, {0.0, 0.0218, 0.0137}, false});
  p.marks.push_back({"Dymola, table 4", {0.012, 1.0}, {21.8086e-3, 13.7143e-3}, 6});
  const std::string s = line_plot_script(p);
  EXPECT_THAT(s, AllOf(HasSubstr("$m0 << EOD\n0.012 0.0218086\n1 0.0137143\nEOD"),
                       HasSubstr("title 'Dymola, table 4'"), HasSubstr("with points pt 6")));
  p.out = "x.eps";
  EXPECT_THROW((void)line_plot_script(p), std::exception);
}

}  // namespace
}  // namespace flexframe
