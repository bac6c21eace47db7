// core/jet.hpp — scalar types for forward-mode automatic differentiation.
//
// A component writes its residuals once, templated on the scalar S. Three scalars are used:
//   double      values,
//   Dual        value plus N directional derivatives (exact Jacobian columns, chunked),
//   Dep         value plus a bit set of the local variables it depends on (incidence pattern).
// Dual and Dep share one implementation, Jet<Tangent>, that differs only in how tangents combine:
// Dual forms the linear combination a·dx + b·dy, Dep takes the union of the dependency sets, so a
// structural dependency survives even where its numerical coefficient happens to be zero.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>

namespace flexframe {

/// Dense tangent: N directional derivatives.
template <int N>
struct DenseTangent {
  static constexpr int size = N;
  std::array<double, N> d{};

  static DenseTangent combine(double a, const DenseTangent& x, double b, const DenseTangent& y) {
    DenseTangent r;
    for (int i = 0; i < N; ++i) r.d[i] = a * x.d[i] + b * y.d[i];
    return r;
  }
  static DenseTangent scale(double a, const DenseTangent& x) {
    DenseTangent r;
    for (int i = 0; i < N; ++i) r.d[i] = a * x.d[i];
    return r;
  }
  void seed(int i) { d[i] = 1.0; }
};

/// Structural tangent: the set of (up to 64) seeded directions a value depends on.
template <int N>
struct MaskTangent {
  static_assert(N <= 64, "MaskTangent holds at most 64 directions");
  static constexpr int size = N;
  std::uint64_t bits = 0;

  static MaskTangent combine(double, const MaskTangent& x, double, const MaskTangent& y) {
    return MaskTangent{x.bits | y.bits};
  }
  static MaskTangent scale(double, const MaskTangent& x) { return x; }
  void seed(int i) { bits |= std::uint64_t{1} << i; }
  bool depends_on(int i) const { return (bits >> i) & 1U; }
};

/// A value with its tangent. Comparisons look at the value only.
template <class T>
struct Jet {
  double v = 0.0;
  T t{};

  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: constants mix freely with jets
  Jet(double value, const T& tangent) : v(value), t(tangent) {}

  Jet& operator+=(const Jet& o) { return *this = *this + o; }
  Jet& operator-=(const Jet& o) { return *this = *this - o; }
  Jet& operator*=(const Jet& o) { return *this = *this * o; }
  Jet& operator/=(const Jet& o) { return *this = *this / o; }

  friend Jet operator+(const Jet& a, const Jet& b) {
    return {a.v + b.v, T::combine(1.0, a.t, 1.0, b.t)};
  }
  friend Jet operator-(const Jet& a, const Jet& b) {
    return {a.v - b.v, T::combine(1.0, a.t, -1.0, b.t)};
  }
  friend Jet operator*(const Jet& a, const Jet& b) {
    return {a.v * b.v, T::combine(b.v, a.t, a.v, b.t)};
  }
  friend Jet operator/(const Jet& a, const Jet& b) {
    const double q = a.v / b.v;
    return {q, T::combine(1.0 / b.v, a.t, -q / b.v, b.t)};
  }
  friend Jet operator+(const Jet& a, double b) { return {a.v + b, a.t}; }
  friend Jet operator+(double a, const Jet& b) { return {a + b.v, b.t}; }
  friend Jet operator-(const Jet& a, double b) { return {a.v - b, a.t}; }
  friend Jet operator-(double a, const Jet& b) { return {a - b.v, T::scale(-1.0, b.t)}; }
  friend Jet operator*(const Jet& a, double b) { return {a.v * b, T::scale(b, a.t)}; }
  friend Jet operator*(double a, const Jet& b) { return {a * b.v, T::scale(a, b.t)}; }
  friend Jet operator/(const Jet& a, double b) { return {a.v / b, T::scale(1.0 / b, a.t)}; }
  friend Jet operator/(double a, const Jet& b) {
    const double q = a / b.v;
    return {q, T::scale(-q / b.v, b.t)};
  }
  friend Jet operator-(const Jet& a) { return {-a.v, T::scale(-1.0, a.t)}; }
  friend Jet operator+(const Jet& a) { return a; }

  friend bool operator<(const Jet& a, const Jet& b) { return a.v < b.v; }
  friend bool operator>(const Jet& a, const Jet& b) { return a.v > b.v; }
  friend bool operator<=(const Jet& a, const Jet& b) { return a.v <= b.v; }
  friend bool operator>=(const Jet& a, const Jet& b) { return a.v >= b.v; }
  friend bool operator==(const Jet& a, const Jet& b) { return a.v == b.v; }
  friend bool operator!=(const Jet& a, const Jet& b) { return a.v != b.v; }

  // chain rule: f(a) with f' evaluated at a
  friend Jet chain(double f, double df, const Jet& a) { return {f, T::scale(df, a.t)}; }
  friend Jet sin(const Jet& a) { return chain(std::sin(a.v), std::cos(a.v), a); }
  friend Jet cos(const Jet& a) { return chain(std::cos(a.v), -std::sin(a.v), a); }
  friend Jet tan(const Jet& a) {
    const double c = std::cos(a.v);
    return chain(std::tan(a.v), 1.0 / (c * c), a);
  }
  friend Jet exp(const Jet& a) {
    const double e = std::exp(a.v);
    return chain(e, e, a);
  }
  friend Jet log(const Jet& a) { return chain(std::log(a.v), 1.0 / a.v, a); }
  // d sqrt(x) = 1/(2 sqrt x); at x = 0 the derivative is taken as 0 (used only for norms of zero)
  friend Jet sqrt(const Jet& a) {
    const double s = std::sqrt(a.v);
    return chain(s, s > 0.0 ? 0.5 / s : 0.0, a);
  }
  friend Jet abs(const Jet& a) { return chain(std::abs(a.v), a.v < 0.0 ? -1.0 : 1.0, a); }
  friend Jet pow(const Jet& a, double p) {
    return chain(std::pow(a.v, p), p * std::pow(a.v, p - 1.0), a);
  }
  friend Jet atan2(const Jet& y, const Jet& x) {
    const double r2 = x.v * x.v + y.v * y.v;
    return {std::atan2(y.v, x.v), T::combine(-y.v / r2, x.t, x.v / r2, y.t)};
  }
};

/// Exact directional derivatives, evaluated in chunks of this many directions.
inline constexpr int kChunk = 16;
using Dual = Jet<DenseTangent<kChunk>>;
/// Structural dependencies, evaluated in chunks of 64 directions.
using Dep = Jet<MaskTangent<64>>;

inline double value(double x) {
  return x;
}
template <class T>
double value(const Jet<T>& x) {
  return x.v;
}

}  // namespace flexframe

namespace Eigen {
template <class T>
struct NumTraits<flexframe::Jet<T>> : NumTraits<double> {
  using Real = flexframe::Jet<T>;
  using NonInteger = flexframe::Jet<T>;
  using Nested = flexframe::Jet<T>;
  using Literal = flexframe::Jet<T>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2 * T::size,
    MulCost = 2 * T::size
  };
};
template <class T, typename Op>
struct ScalarBinaryOpTraits<flexframe::Jet<T>, double, Op> {
  using ReturnType = flexframe::Jet<T>;
};
template <class T, typename Op>
struct ScalarBinaryOpTraits<double, flexframe::Jet<T>, Op> {
  using ReturnType = flexframe::Jet<T>;
};
}  // namespace Eigen
