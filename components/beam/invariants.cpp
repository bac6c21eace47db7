#include "flexframe/components/beam/invariants.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "flexframe/core/errors.hpp"

namespace flexframe {

namespace {

// 5-point Gauss–Legendre on [0, 1]: exact for polynomials of degree 9 (the invariants need 6).
constexpr double kGaussX[5] = {0.046910077030668, 0.230765344947158, 0.5, 0.769234655052842,
                               0.953089922969332};
constexpr double kGaussW[5] = {0.118463442528095, 0.239314335249683, 0.284444444444444,
                               0.239314335249683, 0.118463442528095};

void check(const BeamSpec& b) {
  auto fail = [](const char* name, double v) {
    std::ostringstream s;
    s << "beam." << name << ": must be positive and finite (" << v << ")";
    throw ParameterError(s.str());
  };
  for (auto [name, v] : {std::pair{"L", b.L},
                         {"E", b.E},
                         {"G", b.G},
                         {"rho", b.rho},
                         {"A", b.section.A},
                         {"I_y", b.section.I_y},
                         {"I_z", b.section.I_z},
                         {"K_v", b.section.K_v}})
    if (!(v > 0.0) || !std::isfinite(v)) fail(name, v);
  if (b.nelm < 1 || b.nelm > 10000)
    throw ParameterError("beam.nelm: must be a whole number from 1 to 10000 (" +
                         std::to_string(b.nelm) + ")");
}

/// Collects the entries of one N × N matrix, element by element, for setFromTriplets.
class TripletSink {
 public:
  /// Adds block `e` of an element whose dofs are o .. o + 11 of the unreduced beam; the first
  /// `removed` dofs (frame_a's node, clamped to the reference frame) are dropped.
  void add(const BeamElementInvariants::Mat12& e, int o, int removed) {
    for (int c = 0; c < 12; ++c)
      for (int r = 0; r < 12; ++r)
        if (e(r, c) != 0.0 && o + r >= removed && o + c >= removed)
          t_.emplace_back(o + r - removed, o + c - removed, e(r, c));
  }
  void reserve(std::size_t n) { t_.reserve(n); }
  /// The sum of the added blocks. Duplicates are summed in the order they were added (element
  /// 1 first), as the dense assembly did; entries that cancel to exactly zero are dropped.
  SparseMatrixd matrix(int n) {
    SparseMatrixd m(n, n);
    m.setFromTriplets(t_.begin(), t_.end());
    m.prune([](Eigen::Index, Eigen::Index, double v) { return v != 0.0; });
    m.makeCompressed();
    t_.clear();
    return m;
  }

 private:
  std::vector<Eigen::Triplet<double>> t_;
};

}  // namespace

Eigen::Matrix<double, 3, 12> beam_shape(double xi, double l) {
  const double x2 = xi * xi, x3 = x2 * xi;
  const double h1 = 1 - 3 * x2 + 2 * x3, h2 = 3 * x2 - 2 * x3;    // Hermite, displacement
  const double g1 = (xi - 2 * x2 + x3) * l, g2 = (-x2 + x3) * l;  // Hermite, slope
  Eigen::Matrix<double, 3, 12> S = Eigen::Matrix<double, 3, 12>::Zero();
  S(0, 0) = 1 - xi;  // axial, linear
  S(0, 6) = xi;
  S(1, 1) = h1;  // v with θz = dv/dx
  S(1, 5) = g1;
  S(1, 7) = h2;
  S(1, 11) = g2;
  S(2, 2) = h1;  // w with θy = −dw/dx
  S(2, 4) = -g1;
  S(2, 8) = h2;
  S(2, 10) = -g2;
  return S;  // torsion moves no point of the axis: its inertia is in Jr, Gr, Mr
}

Eigen::Matrix<double, 2, 12> beam_shape_slope(double xi, double l) {
  // d/dx = (1/l)·d/dξ of the Hermite functions of beam_shape
  const double x2 = xi * xi;
  const double h1 = (-6 * xi + 6 * x2) / l, h2 = (6 * xi - 6 * x2) / l;
  const double g1 = 1 - 4 * xi + 3 * x2, g2 = -2 * xi + 3 * x2;
  Eigen::Matrix<double, 2, 12> D = Eigen::Matrix<double, 2, 12>::Zero();
  D(0, 1) = h1;  // v'
  D(0, 5) = g1;
  D(0, 7) = h2;
  D(0, 11) = g2;
  D(1, 2) = h1;  // w', θy = −w'
  D(1, 4) = -g1;
  D(1, 8) = h2;
  D(1, 10) = -g2;
  return D;
}

Eigen::Matrix<double, 12, 12> beam_element_stiffness(const BeamSpec& b, double l) {
  const double EA = b.E * b.section.A, EIy = b.E * b.section.I_y, EIz = b.E * b.section.I_z;
  const double GK = b.G * b.section.K_v;
  Eigen::Matrix<double, 12, 12> K = Eigen::Matrix<double, 12, 12>::Zero();
  auto pair = [&](int i, int j, double kii, double kij) {  // symmetric 2-node coupling
    K(i, i) += kii;
    K(j, j) += kii;
    K(i, j) += kij;
    K(j, i) += kij;
  };
  pair(0, 6, EA / l, -EA / l);  // axial
  pair(3, 9, GK / l, -GK / l);  // torsion
  // bending in the x-y plane: dofs v1 (1), θz1 (5), v2 (7), θz2 (11)
  const int vz[4] = {1, 5, 7, 11};
  const double kz[4][4] = {{12, 6 * l, -12, 6 * l},
                           {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                           {-12, -6 * l, 12, -6 * l},
                           {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
  // bending in the x-z plane: dofs w1 (2), θy1 (4), w2 (8), θy2 (10); θy = −dw/dx flips signs
  const int wy[4] = {2, 4, 8, 10};
  const double sign[4] = {1, -1, 1, -1};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      K(vz[r], vz[c]) += EIz / (l * l * l) * kz[r][c];
      K(wy[r], wy[c]) += EIy / (l * l * l) * kz[r][c] * sign[r] * sign[c];
    }
  return K;
}

SparseMatrixd sparse_from_dense(const Eigen::MatrixXd& m) {
  SparseMatrixd s = m.sparseView(0.0, 0.0);  // keeps every entry that is not exactly zero
  s.makeCompressed();
  return s;
}

BeamElementInvariants beam_element_invariants(const BeamSpec& b, int j) {
  check(b);
  const double l = b.L / b.nelm;
  BeamElementInvariants inv;
  for (int g = 0; g < 5; ++g) {
    const double xi = kGaussX[g];
    const double dm = b.rho * b.section.A * l * kGaussW[g];
    const Eigen::Matrix<double, 3, 12> S = beam_shape(xi, l);
    const Vec3d u0((j - 1 + xi) * l, 0.0, 0.0);
    inv.m += dm;
    inv.U += dm * u0;
    inv.Ukl += dm * u0 * u0.transpose();
    inv.Sbar += dm * S;
    for (int k = 0; k < 3; ++k)
      for (int m = 0; m < 3; ++m) {
        inv.US[3 * k + m] += dm * u0(k) * S.row(m);
        inv.Skl[3 * k + m] += dm * S.row(k).transpose() * S.row(m);
      }
  }
  // polar inertia J_x per length on ω_x + θ̇x(ξ), θx linear between the nodes (dofs 3 and 9)
  const double Jx = b.rho * (b.section.I_y + b.section.I_z);
  inv.Jr(0, 0) = Jx * l;
  inv.Gr(0, 3) = inv.Gr(0, 9) = Jx * l / 2.0;
  inv.mff = inv.Skl[0] + inv.Skl[4] + inv.Skl[8];
  inv.mff(3, 3) += Jx * l / 3.0;
  inv.mff(9, 9) += Jx * l / 3.0;
  inv.mff(3, 9) += Jx * l / 6.0;
  inv.mff(9, 3) += Jx * l / 6.0;
  inv.K = beam_element_stiffness(b, l);
  return inv;
}

BeamGeometricStiffness beam_element_geometric_stiffness(const BeamSpec& b, int j) {
  check(b);
  const double l = b.L / b.nelm, L = b.L, rhoA = b.rho * b.section.A;
  BeamGeometricStiffness kg;
  for (auto& k : kg) k.setZero();
  for (int g = 0; g < 5; ++g) {
    const double x = (j - 1 + kGaussX[g]) * l, dx = l * kGaussW[g];
    const Eigen::Matrix<double, 2, 12> D = beam_shape_slope(kGaussX[g], l);
    const Eigen::Matrix<double, 12, 12> DtD = D.transpose() * D;  // S_v'ᵀS_v' + S_w'ᵀS_w'
    kg[0] += dx * DtD;                                            // per unit N_b
    kg[1] -= dx * rhoA * (L - x) * DtD;                           // per unit α_x
    kg[2] += dx * rhoA * 0.5 * (L * L - x * x) * DtD;             // per unit ω_y² + ω_z²
  }
  return kg;
}

std::array<SparseMatrixd, 3> beam_geometric_stiffness(const BeamSpec& b) {
  check(b);
  constexpr int kRemoved = 6;  // node 1, clamped to frame_a (as in beam_invariants)
  std::array<TripletSink, 3> sinks;
  for (auto& s : sinks) s.reserve(64 * static_cast<std::size_t>(b.nelm));
  for (int j = 1; j <= b.nelm; ++j) {
    const BeamGeometricStiffness e = beam_element_geometric_stiffness(b, j);
    for (int k = 0; k < 3; ++k) sinks[k].add(e[k], 6 * (j - 1), kRemoved);
  }
  std::array<SparseMatrixd, 3> kg;
  for (int k = 0; k < 3; ++k) kg[k] = sinks[k].matrix(6 * b.nelm);
  return kg;
}

FlexibleInvariants beam_invariants(const BeamSpec& b) {
  check(b);
  // tangent frame at frame_a: node 1 is clamped to the reference frame, its six dofs removed
  constexpr int kRemoved = 6;
  const int n = 6 * b.nelm;
  FlexibleInvariants inv;
  inv.n = n;
  // the unreduced beam has 6·(nelm + 1) dofs; element j's are o .. o + 11, o = 6·(j − 1)
  Eigen::MatrixXd Sbar = Eigen::MatrixXd::Zero(3, n + kRemoved);
  Eigen::MatrixXd Gr = Eigen::MatrixXd::Zero(3, n + kRemoved);
  std::array<Eigen::RowVectorXd, 9> US;
  for (auto& r : US) r = Eigen::RowVectorXd::Zero(n + kRemoved);
  std::array<TripletSink, 11> sinks;  // Skl[0..8], mff, K
  for (auto& s : sinks) s.reserve(144 * static_cast<std::size_t>(b.nelm));
  for (int j = 1; j <= b.nelm; ++j) {
    const BeamElementInvariants e = beam_element_invariants(b, j);
    const int o = 6 * (j - 1);
    inv.m += e.m;
    inv.U += e.U;
    inv.Ukl += e.Ukl;
    Sbar.middleCols(o, 12) += e.Sbar;
    for (int k = 0; k < 9; ++k) {
      US[k].segment(o, 12) += e.US[k];
      sinks[k].add(e.Skl[k], o, kRemoved);
    }
    sinks[9].add(e.mff, o, kRemoved);
    sinks[10].add(e.K, o, kRemoved);
    inv.Jr += e.Jr;
    Gr.middleCols(o, 12) += e.Gr;
  }
  inv.Sbar = Sbar.rightCols(n);
  for (int k = 0; k < 9; ++k) {
    inv.US[k] = US[k].tail(n);
    inv.Skl[k] = sinks[k].matrix(n);
  }
  inv.mff = sinks[9].matrix(n);
  inv.K = sinks[10].matrix(n);
  inv.Gr = Gr.rightCols(n);
  return inv;
}

}  // namespace flexframe
