// flexframe/core/jet.hpp — scalar types for forward-mode automatic differentiation.
//
// A component writes its residuals once, templated on the scalar S. Three scalars are used:
//   double      values,
//   Dual        value plus N directional derivatives (exact Jacobian columns, chunked),
//   Dep         value plus the set of local variables it depends on (incidence pattern).
// Dual and Dep share one implementation, Jet<Tangent>, that differs only in how tangents combine:
// Dual forms the linear combination a·dx + b·dy, Dep takes the union of the dependency sets, so a
// structural dependency survives even where its numerical coefficient happens to be zero.
//
// Dep records each union as a node of a DepTape instead of carrying the set: one evaluation of a
// component's residual, O(operations) nodes, then each equation's variables are the leaves its
// node reaches. (A bit set over the n local variables would cost n/64 evaluations of the whole
// residual, or n/8 bytes per temporary: quadratic for a flexible body with thousands of dofs.)
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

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

/// The record of one structural evaluation. Nodes 0 .. n_leaves − 1 are the seeded variables;
/// each later node stands for the union of the dependency sets of two earlier nodes.
class DepTape {
 public:
  explicit DepTape(int n_leaves) : n_leaves_(n_leaves) {}
  int n_leaves() const { return n_leaves_; }
  /// Number of nodes, leaves included.
  int size() const { return n_leaves_ + static_cast<int>(parents_.size()); }
  /// A new node for the union of nodes a and b.
  int unite(int a, int b) {
    parents_.push_back({a, b});
    return size() - 1;
  }
  /// Appends the leaves that `node` reaches to `out`, in increasing order (none for node −1).
  /// Time proportional to the nodes reached.
  void leaves(int node, std::vector<int>& out) {
    if (node < 0) return;
    const std::size_t first = out.size();
    seen_.resize(size(), 0);
    ++epoch_;
    stack_.assign(1, node);
    seen_[node] = epoch_;
    while (!stack_.empty()) {
      const int v = stack_.back();
      stack_.pop_back();
      if (v < n_leaves_) {
        out.push_back(v);
        continue;
      }
      for (int p : parents_[v - n_leaves_])
        if (seen_[p] != epoch_) {
          seen_[p] = epoch_;
          stack_.push_back(p);
        }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  }

 private:
  int n_leaves_;
  std::vector<std::array<int, 2>> parents_;
  std::vector<int> seen_, stack_;  // scratch of leaves(): node -> epoch of the last visit
  int epoch_ = 0;
};

/// Structural tangent: a node of a DepTape (−1: depends on nothing, as a constant).
struct TapeTangent {
  static constexpr int size = 1;
  DepTape* tape = nullptr;
  int node = -1;

  static TapeTangent combine(double, const TapeTangent& x, double, const TapeTangent& y) {
    if (x.node < 0 || x.node == y.node) return y;  // ∅ ∪ Y = Y, X ∪ X = X
    if (y.node < 0) return x;
    return TapeTangent{x.tape, x.tape->unite(x.node, y.node)};
  }
  static TapeTangent scale(double, const TapeTangent& x) { return x; }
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
/// Structural dependencies, recorded on a DepTape.
using Dep = Jet<TapeTangent>;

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
