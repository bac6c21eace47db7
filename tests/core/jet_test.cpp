// Forward-mode AD scalars: derivatives against closed forms, structure against by-hand sets.
#include "flexframe/core/jet.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/core/math.hpp"
#include "flexframe/core/taylor.hpp"

namespace flexframe {
namespace {

Dual seeded(double v, int direction) {
  Dual x(v);
  x.t.seed(direction);
  return x;
}

TEST(Jet, ChainRuleMatchesClosedForms) {
  const double a = 0.7, b = -1.3;
  const Dual x = seeded(a, 0), y = seeded(b, 1);
  // f = sin(x)·y² / (1 + x²) + exp(x·y) − sqrt(x) + atan2(y, x)
  const Dual f = sin(x) * y * y / (1.0 + x * x) + exp(x * y) - sqrt(x) + atan2(y, x);
  const double q = 1.0 + a * a;
  const double df_dx = std::cos(a) * b * b / q - std::sin(a) * b * b * 2.0 * a / (q * q) +
                       b * std::exp(a * b) - 0.5 / std::sqrt(a) - b / (a * a + b * b);
  const double df_dy = 2.0 * std::sin(a) * b / q + a * std::exp(a * b) + a / (a * a + b * b);
  EXPECT_NEAR(f.t.d[0], df_dx, 1e-14);
  EXPECT_NEAR(f.t.d[1], df_dy, 1e-14);
  EXPECT_EQ(f.t.d[2], 0.0);
}

TEST(Jet, PowLogCosTanAndCompoundAssignment) {
  const double a = 1.7;
  Dual x = seeded(a, 3);
  Dual g = pow(x, 2.5) + log(x) + cos(x) + tan(x);
  g *= 2.0;
  g -= x;
  g /= 3.0;
  const double c = std::cos(a);
  const double expected =
      (2.0 * (2.5 * std::pow(a, 1.5) + 1.0 / a - std::sin(a) + 1.0 / (c * c)) - 1.0) / 3.0;
  EXPECT_NEAR(g.t.d[3], expected, 1e-13);
}

/// The variables (tape leaves) a Dep depends on, in increasing order.
std::vector<int> dependencies(DepTape& tape, const Dep& x) {
  std::vector<int> out;
  tape.leaves(x.t.node, out);
  return out;
}

TEST(Jet, DepKeepsStructuralDependenceThroughZeroCoefficients) {
  DepTape tape(2);
  const Dep x(0.0, TapeTangent{&tape, 0}), y(2.0, TapeTangent{&tape, 1});
  const Dep p = x * y;  // ∂p/∂y = x = 0 numerically, yet p depends on y structurally
  EXPECT_EQ(dependencies(tape, p), (std::vector<int>{0, 1}));
  const Dep s = sin(x) * 0.0 + 3.0;  // a zero factor does not remove the dependence either
  EXPECT_EQ(dependencies(tape, s), std::vector<int>{0});
  EXPECT_TRUE(dependencies(tape, Dep(3.0) * 2.0).empty());  // a constant depends on nothing
}

TEST(Jet, DepTapeRecordsOnlyNewUnionsAndReportsEachVariableOnce) {
  // a chain of sums over n variables: one node per new union, each leaf reached once
  const int n = 1000;
  DepTape tape(n);
  std::vector<Dep> v;
  for (int j = 0; j < n; ++j) v.emplace_back(1.0, TapeTangent{&tape, j});
  Dep s(0.0);
  for (int j = 0; j < n; ++j) s += v[j] * v[j] + 1.0;  // x ∪ x and ∅ ∪ x add no node
  EXPECT_EQ(tape.size(), n + (n - 1));
  const std::vector<int> d = dependencies(tape, s + s);
  ASSERT_EQ(static_cast<int>(d.size()), n);
  for (int j = 0; j < n; ++j) EXPECT_EQ(d[j], j);
}

TEST(Jet, WorksInsideEigenExpressions) {
  Vec3<Dual> v(seeded(1.0, 0), seeded(2.0, 1), seeded(3.0, 2));
  const Mat3d m = (Mat3d() << 1, 2, 0, 0, 1, 4, 5, 0, 1).finished();
  const Vec3<Dual> mv = m * v;  // derivative of m·v with respect to v is m
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(mv(i).t.d[j], m(i, j));
  const Dual n2 = v.squaredNorm();  // d|v|²/dv = 2v
  EXPECT_EQ(n2.t.d[0], 2.0);
  EXPECT_EQ(n2.t.d[2], 6.0);
  const Vec3<Dual> c = v.cross(Vec3d(0, 0, 1).cast<Dual>());  // (v2, −v1, 0)
  EXPECT_EQ(c(0).t.d[1], 1.0);
  EXPECT_EQ(c(1).t.d[0], -1.0);
}

TEST(Taylor2, RatesOfProductsAndRotationsAreTheClosedForms) {
  // x(t) = sin(ω·t) at t0: ẋ = ω·cos, ẍ = −ω²·sin; y = x·cos(x) differentiated by hand
  const double w = 3.0, t0 = 0.4, x = std::sin(w * t0), xd = w * std::cos(w * t0),
               xdd = -w * w * std::sin(w * t0);
  const Taylor2<double> X = Taylor2<double>::from_rates(x, xd, xdd);
  const Taylor2<double> Y = X * cos(X);
  const double yd = xd * std::cos(x) - x * std::sin(x) * xd;
  const double ydd = xdd * std::cos(x) - 2 * xd * xd * std::sin(x) - x * std::cos(x) * xd * xd -
                     x * std::sin(x) * xdd;
  EXPECT_NEAR(Y.rate(0), x * std::cos(x), 1e-15);
  EXPECT_NEAR(Y.rate(1), yd, 1e-14);
  EXPECT_NEAR(Y.rate(2), ydd, 1e-13);
  // a planar rotation through Eigen: d/dt T(φ) = −φ̇·skew(n)·T for T the transform into the
  // rotated frame (math.hpp), and its second rate (−φ̈·skew(n) + φ̇²·skew(n)²)·T
  const Vec3d n = Vec3d::UnitZ();
  const Mat3<Taylor2<double>> T = planar_rotation<Taylor2<double>>(n, X);
  const Mat3d T0 = planar_rotation<double>(n, x), K = skew<double>(n);
  const Mat3d Td = -xd * K * T0, Tdd = (-xdd * K + xd * xd * K * K) * T0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(T(i, j).rate(1), Td(i, j), 1e-14);
      EXPECT_NEAR(T(i, j).rate(2), Tdd(i, j), 1e-13);
    }
  // the coefficients may be AD scalars: ∂ẏ/∂ẋ = cos(x) − x·sin(x) from a Dual seed on ẋ
  Dual dxd(xd);
  dxd.t.d[0] = 1.0;
  const Taylor2<Dual> XD(Dual(x), dxd, Dual(0.5 * xdd));
  EXPECT_NEAR((XD * cos(XD)).rate(1).t.d[0], std::cos(x) - x * std::sin(x), 1e-14);
}

}  // namespace
}  // namespace flexframe
