// `flexframe view`: the drawn centre line (app/view.hpp's beam_samples) against the closed-form
// cantilever, whose deflection under a tip load is the cubic the Hermite shape functions hold
// exactly between the nodes, and the command as a user runs it. The page in a browser is
// tests/viewer/view_test.sh.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "app/view.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using cli::BeamNode;
using test::run_cli;
using test::scratch;
using test::slurp;
using ::testing::AllOf;
using ::testing::HasSubstr;

/// v(x) = c·x²·(3L − x) along `ey`, slope c·x·(2L − x)·3 … for a beam along `ex` from `origin`.
struct Cubic {
  Vec3d origin{0.5, -0.2, 0.3}, ex = Vec3d(1, 2, 2).normalized(), ey = Vec3d(-2, 1, 0).normalized();
  double L = 2.0, c = 1e-3, stretch = 2e-4, twist = 0.05;
  Vec3d ez() const { return ex.cross(ey); }
  double v(double x) const { return c * x * x * (3 * L - x); }
  double slope(double x) const { return c * 3 * x * (2 * L - x); }
  BeamNode node(double x) const {
    // a rotation θ_z about ez turns ex towards ey: the slope; the twist about ex is linear
    const Vec3d u = stretch * x * ex + v(x) * ey;
    return {origin + x * ex + u, u, slope(x) * ez() + twist * x / L * ex};
  }
};

TEST(BeamSamples, BetweenTheNodesTheyFollowTheCubicExactly) {
  const Cubic c;
  std::vector<BeamNode> nodes;
  for (int k = 0; k <= 4; ++k) nodes.push_back(c.node(c.L * k / 4));
  for (double scale : {1.0, 30.0}) {
    const std::vector<cli::BeamSample> s = cli::beam_samples(nodes, c.ey, scale, 8);
    ASSERT_EQ(s.size(), 4u * 8u + 1u);
    for (std::size_t j = 0; j < s.size(); ++j) {
      const double x = c.L * static_cast<double>(j) / 32.0;
      // undeformed place plus the magnified displacement: exact for a cubic and a linear stretch
      const Vec3d expect = c.origin + x * c.ex + scale * (c.stretch * x * c.ex + c.v(x) * c.ey);
      EXPECT_LT((s[j].p - expect).norm(), 1e-12) << "sample " << j << " scale " << scale;
      // the section: orthonormal, normal to the deformed tangent (1, scale·v'(x)) / |…|
      const Vec3d t = (c.ex * (1 + scale * c.stretch) + scale * c.slope(x) * c.ey).normalized();
      EXPECT_NEAR(s[j].ey.dot(t), 0.0, 1e-12);
      EXPECT_NEAR(s[j].ey.norm(), 1.0, 1e-12);
      EXPECT_LT((s[j].ez - t.cross(s[j].ey)).norm(), 1e-12);
      // turned by the twist about the axis: ez's component along ey is sin(twist) (small slope)
      const double phi = scale * c.twist * x / c.L;
      if (scale == 1.0) {
        EXPECT_NEAR(s[j].ez.dot(c.ey), -std::sin(phi), 2e-5) << j;
      }
    }
  }
}

/// The numbers of the array `key` of the object named `name` in a page's data.
std::vector<double> array_of(const std::string& page, const std::string& name,
                             const std::string& key) {
  std::size_t at = page.find("\"name\":\"" + name + "\"");
  at = at == std::string::npos ? at : page.find("\"" + key + "\":[", at);
  std::vector<double> out;
  if (at == std::string::npos) return out;
  at = page.find('[', at) + 1;
  const std::size_t end = page.find(']', at);
  std::istringstream in(page.substr(at, end - at));
  for (std::string v; std::getline(in, v, ',');) out.push_back(std::stod(v));
  return out;
}

Vec3d last_point(const std::vector<double>& a) {
  return {a[a.size() - 3], a[a.size() - 2], a[a.size() - 1]};
}

#ifndef FLEXFRAME_HAVE_VIEWER_PAGE_TESTS
#define SKIP_WITHOUT_THE_PAGE() \
  GTEST_SKIP() << "built without the viewer page (npm ci in viewer/: scripts/install-deps.sh)"
#else
#define SKIP_WITHOUT_THE_PAGE() (void)0
#endif

TEST(ViewCli, MagnifiedBeamsStayJoinedToWhatTheyCarry) {
  SKIP_WITHOUT_THE_PAGE();
  // at ×50 the first beam's tip moves 0.09 m from its true place: the body it carries, and the
  // second beam behind it, must move with it; so must a segment with the one before it
  const std::string csv = scratch(".csv"), html = scratch(".html");
  ASSERT_EQ(run_cli("run TwoBeamsAndBody --t-end 0.1 --out " + csv).status, 0);
  ASSERT_EQ(run_cli("view " + csv + " --scale 50 --out " + html).status, 0);
  std::string page = slurp(html);
  // 6 significant digits in the page: 1e-5 m on parts of about a metre
  const Vec3d tip = last_point(array_of(page, "beam1", "p"));
  EXPECT_LT((tip - last_point(array_of(page, "body", "frame_a"))).norm(), 1e-5);
  const std::string seg = scratch("_seg.csv");
  ASSERT_EQ(
      run_cli("run FreeBeam --set segments=3 --set zeta=0.01 --t-end 0.01 --out " + seg).status, 0);
  ASSERT_EQ(run_cli("view " + seg + " --scale 50 --out " + html).status, 0);
  page = slurp(html);
  const std::vector<double> s1 = array_of(page, "beam.segment[1]", "p"),
                            s2 = array_of(page, "beam.segment[2]", "p");
  ASSERT_EQ(s1.size(), s2.size());
  const std::size_t per_frame = s1.size() / 11;  // 11 rows, 3 numbers per sample
  const std::size_t last = s1.size() - per_frame;
  const Vec3d end1 = last_point(s1), start2(s2[last], s2[last + 1], s2[last + 2]);
  EXPECT_LT((end1 - start2).norm(), 1e-5);
}

TEST(ViewCli, WritesAPageWithTheBeamsBodiesAndFramesOfTheResults) {
  SKIP_WITHOUT_THE_PAGE();
  const std::string csv = scratch(".csv"), html = scratch(".html");
  ASSERT_EQ(run_cli("run TwoBeamsAndBody --t-end 0.01 --out " + csv).status, 0);
  const auto o = run_cli("view " + csv + " --scale 50 --out " + html);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("2 beams (82 points), 1 bodies"));
  const std::string page = slurp(html);
  EXPECT_THAT(page, AllOf(HasSubstr("\"name\":\"beam1\""), HasSubstr("\"name\":\"body\""),
                          HasSubstr("\"scale\":50"), HasSubstr("\"samples\":41")));
  EXPECT_THAT(page, ::testing::Not(HasSubstr("/*FLEXFRAME_DATA*/null")));
  // nothing is fetched when it opens: no URL to load a script or a style from
  EXPECT_THAT(page, ::testing::Not(HasSubstr("src=\"http")));
  EXPECT_FALSE(std::filesystem::exists(scratch(".incomplete.html")));
}

TEST(ViewCli, WhatCannotBeDrawnIsExplained) {
  const std::string csv = scratch(".csv");
  // only the joint angle: no frames, nodes or bodies
  ASSERT_EQ(run_cli("run Pendulum --t-end 0.1 --vars rev.phi --out " + csv).status, 0);
  auto o = run_cli("view " + csv + " --out " + scratch(".html"));
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("nothing to draw"));
  o = run_cli("view " + csv + " --scale -3");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("--scale must be a positive finite number"));
  // a beam with part of its node outputs
  ASSERT_EQ(
      run_cli("run ForceXZTorqueXZ --t-end 0.001 --vars 'beam.node[*].r_0*' --out " + csv).status,
      0);
  o = run_cli("view " + csv);
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("r_0, u_0 and theta_0 are needed to draw beam"));
}

TEST(ViewCli, VtkAloneWithoutThePage) {
  const std::string csv = scratch(".csv"), dir = scratch("_vtk");
  ASSERT_EQ(run_cli("run ForceXZTorqueXZ --t-end 0.004 --out " + csv).status, 0);
  const auto o = run_cli("view " + csv + " --vtk " + dir + " --max-frames 3");
  ASSERT_EQ(o.status, 0) << o.err;
  const std::string stem = std::filesystem::path(csv).stem().string();
  const std::string pvd = slurp(dir + "/" + stem + ".pvd");
  EXPECT_THAT(pvd, AllOf(HasSubstr("timestep=\"0\""), HasSubstr("timestep=\"0.004\""),
                         HasSubstr(stem + "_0002.vtp")));
  EXPECT_FALSE(std::filesystem::exists(dir + "/" + stem + "_0003.vtp"));
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(csv).replace_extension(".html")));
}

}  // namespace
}  // namespace flexframe
