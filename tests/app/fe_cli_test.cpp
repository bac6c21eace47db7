// `flexframe fe` and the CalculiX recipe of docs/fe-import.md, end to end: a solid cantilever
// meshed and exported by ccx, converted by scripts/fe/ccx-to-flexframe.sh, read by flexframe,
// against beam theory and the box's closed-form inertia.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::HasSubstr;

/// The number after "<name> = " in `text` (NaN when absent). (No std::regex: GCC 12 warns
/// inside it at -O1 with the sanitizers, and the build treats warnings as errors.)
double value_of(const std::string& text, const std::string& name) {
  const std::string key = name + " = ";
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

/// The numbers after `key` in `text`, up to `count` of them, separated by blanks.
std::vector<double> numbers_after(const std::string& text, const std::string& key, int count) {
  std::vector<double> out;
  const auto at = text.find(key);
  if (at == std::string::npos) return out;
  std::istringstream in(text.substr(at + key.size()));
  double v = 0.0;
  while (static_cast<int>(out.size()) < count && in >> v) out.push_back(v);
  return out;
}

TEST(FeCli, ExportedBeamReadsBackAsTheBeam) {
  // the thesis beam's files: 5 elements; its first frequency with frame_b free is the clamped
  // beam's 41.13 Hz (thesis table 3: 41.13 Hz from the 5-element model's matrices)
  const std::string dir = test::scratch("_beam");
  ASSERT_EQ(test::run_cli("fe --export-beam " + dir).status, 0);
  const test::CliOutput o = test::run_cli("fe " + dir + " --frequencies 1 --modes 4");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("with rotations: second-order inertia terms lumped"));
  EXPECT_NEAR(value_of(o.out, "frequency[1]"), 41.13, 0.01);
  EXPECT_THAT(o.out, HasSubstr("body: modal, 6 static modes of frame_b + 4 normal modes"));
  const test::CliOutput bad = test::run_cli("fe " + dir + " --load 1,2,3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("--load '1,2,3': expected fx,fy,fz,tx,ty,tz (6 numbers), got 3"));
}

TEST(FeCli, CalculixCantileverAgreesWithBeamTheory) {
  // docs/fe-import.md, step by step: steel, L = 0.2 m, a = 0.02 m square, 20 × 2 × 2 C3D20
  const std::string dir = test::scratch("_ccx");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string src = FLEXFRAME_SOURCE_DIR;
  const std::string steps = "cd " + dir + " && python3 " + src +
                            "/scripts/fe/cantilever-deck.py bar.inp && OMP_NUM_THREADS=1 ccx -i "
                            "bar > ccx.log 2>&1 && bash " +
                            src + "/scripts/fe/ccx-to-flexframe.sh bar body > convert.log 2>&1";
  ASSERT_EQ(std::system(steps.c_str()), 0)
      << "the recipe failed (is calculix-ccx installed? scripts/install-deps.sh installs it): "
      << test::slurp(dir + "/ccx.log") << test::slurp(dir + "/convert.log");
  const test::CliOutput o =
      test::run_cli("fe " + dir + "/body --frequencies 1 --load 0,0,-100,0,0,0", 300);
  ASSERT_EQ(o.status, 0) << o.err;
  const double E = 210e9, nu = 0.3, rho = 7850.0, L = 0.2, a = 0.02, P = 100.0;
  const double A = a * a, I = a * a * a * a / 12.0, G = E / (2.0 * (1.0 + nu)), m = rho * A * L;
  // exact (consistent mass of undistorted quadratic bricks integrates x² exactly): mass, and
  // the box's inertia about frame_a's origin, the centre of its clamped face
  EXPECT_THAT(o.out, HasSubstr("translations only: every invariant exact"));
  EXPECT_NEAR(value_of(o.out, "mass"), m, 1e-9 * m);  // printed to 12 digits
  const std::vector<double> j = numbers_after(o.out, "inertia about frame_a's origin [kg m2]: ", 2);
  ASSERT_EQ(j.size(), 2u) << o.out;
  EXPECT_NEAR(j[0], m * (a * a + a * a) / 12.0, 1e-7 * m * a * a);
  EXPECT_NEAR(j[1], m * (L * L / 3.0 + a * a / 12.0), 1e-7 * m * L * L);
  // first bending frequency against Euler–Bernoulli, (β1·L)² = 1.8751²: L/h = 10, so shear and
  // rotary inertia lower it by 0.8 % (Timoshenko, κ = 5/6) and the mesh and the fully clamped
  // face raise it by about as much (measured 417.40 Hz against 417.76 Hz): within 1 %
  const double f_eb =
      1.875104068711961 * 1.875104068711961 / (2.0 * M_PI * L * L) * std::sqrt(E * I / (rho * A));
  EXPECT_NEAR(value_of(o.out, "frequency[1]"), f_eb, 0.01 * f_eb);
  // static tip deflection of the rigid tip face under 100 N: P·L³/(3EI) + P·L/(κ·G·A); the
  // clamped face, which also stops the Poisson contraction there, stiffens the root by about
  // 1 % at L/h = 10 (measured -1.05 %; -0.88 % on 30 × 3 × 3): within 1.5 %
  const double deflection = P * L * L * L / (3.0 * E * I) + P * L / (5.0 / 6.0 * G * A);
  EXPECT_NEAR(-value_of(o.out, "u_b[3]"), deflection, 0.015 * deflection);
  // the tip face's rotation, which pins the sign of the rigid interface's θ_b × r: a force in
  // −z turns it about +y by P·L²/(2EI) (measured −0.7 %; the same 1.5 %)
  const double slope = P * L * L / (2.0 * E * I);
  EXPECT_NEAR(value_of(o.out, "theta_b[2]"), slope, 0.015 * slope);
}

}  // namespace
}  // namespace flexframe
