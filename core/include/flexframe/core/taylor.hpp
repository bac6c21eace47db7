// flexframe/core/taylor.hpp — Taylor2<S>: a quantity's second-order Taylor polynomial in time,
//   x(t + τ) = c0 + c1·τ + c2·τ² + O(τ³),   c1 = ẋ, c2 = ẍ/2,
// with coefficients of any scalar S (double, Dual, Dep). Evaluating an equation g(x) on Taylor2
// inputs gives g, ġ and g̈/2 at once (univariate Taylor-mode differentiation): how a component
// states the first and second time derivatives of an equation without writing them out
// (the massless FlexibleBody's rate equations, the loads' flow rates).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "flexframe/core/jet.hpp"

namespace flexframe {

template <class S>
struct Taylor2 {
  S c0{}, c1{}, c2{};

  Taylor2() = default;
  Taylor2(double value) : c0(value), c1(0.0), c2(0.0) {}  // NOLINT: constants mix freely
  Taylor2(const S& x0, const S& x1, const S& x2) : c0(x0), c1(x1), c2(x2) {}
  /// From a value and its first and second time derivatives.
  static Taylor2 from_rates(const S& x, const S& xd, const S& xdd) { return {x, xd, S(0.5 * xdd)}; }
  /// The k-th time derivative (k = 0, 1, 2).
  S rate(int k) const { return k == 0 ? c0 : k == 1 ? c1 : S(2.0 * c2); }

  Taylor2& operator+=(const Taylor2& o) { return *this = *this + o; }
  Taylor2& operator-=(const Taylor2& o) { return *this = *this - o; }
  Taylor2& operator*=(const Taylor2& o) { return *this = *this * o; }

  friend Taylor2 operator+(const Taylor2& a, const Taylor2& b) {
    return {a.c0 + b.c0, a.c1 + b.c1, a.c2 + b.c2};
  }
  friend Taylor2 operator-(const Taylor2& a, const Taylor2& b) {
    return {a.c0 - b.c0, a.c1 - b.c1, a.c2 - b.c2};
  }
  friend Taylor2 operator-(const Taylor2& a) { return {-a.c0, -a.c1, -a.c2}; }
  friend Taylor2 operator+(const Taylor2& a) { return a; }
  friend Taylor2 operator*(const Taylor2& a, const Taylor2& b) {
    return {a.c0 * b.c0, a.c0 * b.c1 + a.c1 * b.c0, a.c0 * b.c2 + a.c1 * b.c1 + a.c2 * b.c0};
  }
  friend Taylor2 operator*(const Taylor2& a, double b) { return {a.c0 * b, a.c1 * b, a.c2 * b}; }
  friend Taylor2 operator*(double a, const Taylor2& b) { return b * a; }
  friend Taylor2 operator/(const Taylor2& a, double b) { return a * (1.0 / b); }
  friend Taylor2 operator+(const Taylor2& a, double b) { return {a.c0 + b, a.c1, a.c2}; }
  friend Taylor2 operator+(double a, const Taylor2& b) { return b + a; }
  friend Taylor2 operator-(const Taylor2& a, double b) { return {a.c0 - b, a.c1, a.c2}; }
  friend Taylor2 operator-(double a, const Taylor2& b) { return -b + a; }

  // f(x(τ)) = f(c0) + f'·c1·τ + (f'·c2 + ½f''·c1²)·τ²
  friend Taylor2 sin(const Taylor2& a) {
    using std::cos;
    using std::sin;
    const S s = sin(a.c0), c = cos(a.c0);
    return {s, c * a.c1, c * a.c2 - 0.5 * s * a.c1 * a.c1};
  }
  friend Taylor2 cos(const Taylor2& a) {
    using std::cos;
    using std::sin;
    const S s = sin(a.c0), c = cos(a.c0);
    return {c, -s * a.c1, -s * a.c2 - 0.5 * c * a.c1 * a.c1};
  }
};

}  // namespace flexframe

namespace Eigen {
template <class S>
struct NumTraits<flexframe::Taylor2<S>> : NumTraits<double> {
  using Real = flexframe::Taylor2<S>;
  using NonInteger = flexframe::Taylor2<S>;
  using Nested = flexframe::Taylor2<S>;
  using Literal = flexframe::Taylor2<S>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 3,
    AddCost = 3,
    MulCost = 9
  };
};
template <class S, typename Op>
struct ScalarBinaryOpTraits<flexframe::Taylor2<S>, double, Op> {
  using ReturnType = flexframe::Taylor2<S>;
};
template <class S, typename Op>
struct ScalarBinaryOpTraits<double, flexframe::Taylor2<S>, Op> {
  using ReturnType = flexframe::Taylor2<S>;
};
}  // namespace Eigen
