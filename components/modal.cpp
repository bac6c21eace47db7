#include "components/modal.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <cmath>

#include "core/errors.hpp"

namespace flexframe {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Dense Φᵀ·A·Φ of a sparse A.
Eigen::MatrixXd project(const SparseMatrixd& a, const Eigen::MatrixXd& phi) {
  return phi.transpose() * (a * phi);
}

/// A reduced matrix as FlexibleData stores it; symmetrised when the full one is symmetric, so
/// that rounding in the products leaves no asymmetry.
SparseMatrixd reduced(const SparseMatrixd& a, const Eigen::MatrixXd& phi, bool symmetric) {
  if (a.size() == 0) return a;
  Eigen::MatrixXd r = project(a, phi);
  if (symmetric) r = 0.5 * (r + r.transpose()).eval();
  // entries at the rounding level of the products (|r_ij| ≤ 1e-14·max|r|) are zeros that
  // rounding missed: dropped, so that the pattern does not depend on the platform's rounding
  const double floor = 1e-14 * r.cwiseAbs().maxCoeff();
  r = r.unaryExpr([floor](double x) { return std::abs(x) <= floor ? 0.0 : x; }).eval();
  return sparse_from_dense(r);
}

}  // namespace

ModalBasis craig_bampton_basis(const FlexibleData& full, int modes, const std::string& owner) {
  const int n = full.inv.n;
  if (modes < 1 || modes > n - 6)
    throw ParameterError(owner + ".modes: must be between 1 and " + std::to_string(n - 6) +
                         " (the beam's deformation dofs less frame_b's six), got " +
                         std::to_string(modes));
  // boundary: frame_b's dofs u_b, θ_b in that order; interior: the rest, in their order
  std::vector<int> boundary(full.u_b.begin(), full.u_b.end());
  boundary.insert(boundary.end(), full.theta_b.begin(), full.theta_b.end());
  std::vector<int> interior_of(n, -1), interior;
  std::vector<bool> is_boundary(n, false);
  for (int b : boundary) is_boundary[b] = true;
  for (int j = 0; j < n; ++j)
    if (!is_boundary[j]) {
      interior_of[j] = static_cast<int>(interior.size());
      interior.push_back(j);
    }
  const int ni = static_cast<int>(interior.size());
  // K_ii, K_ib, M_ii from the sparse matrices
  std::vector<Eigen::Triplet<double>> kii, mii;
  Eigen::MatrixXd kib = Eigen::MatrixXd::Zero(ni, 6);
  std::vector<int> boundary_of(n, -1);
  for (int k = 0; k < 6; ++k) boundary_of[boundary[k]] = k;
  for (int c = 0; c < n; ++c)
    for (SparseMatrixd::InnerIterator it(full.inv.K, c); it; ++it) {
      const int r = static_cast<int>(it.row());
      if (interior_of[r] < 0) continue;
      if (interior_of[c] >= 0)
        kii.emplace_back(interior_of[r], interior_of[c], it.value());
      else
        kib(interior_of[r], boundary_of[c]) += it.value();
    }
  for (int c = 0; c < n; ++c)
    for (SparseMatrixd::InnerIterator it(full.inv.mff, c); it; ++it) {
      const int r = static_cast<int>(it.row());
      if (interior_of[r] >= 0 && interior_of[c] >= 0)
        mii.emplace_back(interior_of[r], interior_of[c], it.value());
    }
  SparseMatrixd k_ii(ni, ni), m_ii(ni, ni);
  k_ii.setFromTriplets(kii.begin(), kii.end());
  m_ii.setFromTriplets(mii.begin(), mii.end());

  ModalBasis basis;
  // constraint modes: q_i = −K_ii⁻¹·K_ib
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(k_ii);
  if (ldlt.info() != Eigen::Success)
    throw ParameterError(owner + ".modes: the stiffness with frame_b held is singular");
  const Eigen::MatrixXd psi = -ldlt.solve(kib);
  // fixed-interface normal modes, the lowest; a group of equal frequencies (a square section's
  // bending pairs in y and z) is kept whole, or the one member kept would lie in a direction
  // that rounding picks and make the beam anisotropic
  const Eigen::MatrixXd k_dense(k_ii), m_dense(m_ii);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k_dense, m_dense);
  if (eig.info() != Eigen::Success)
    throw ParameterError(owner + ".modes: the eigenvalue problem with frame_b held failed");
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  int kept = modes;
  while (kept < ni && lambda(kept) - lambda(kept - 1) <= 1e-8 * std::abs(lambda(kept))) ++kept;
  basis.phi = Eigen::MatrixXd::Zero(n, 6 + kept);
  for (int k = 0; k < 6; ++k) {
    basis.phi(boundary[k], k) = 1.0;
    for (int i = 0; i < ni; ++i) basis.phi(interior[i], k) = psi(i, k);
  }
  basis.frequencies.resize(kept);
  for (int m = 0; m < kept; ++m) {
    basis.frequencies(m) = std::sqrt(std::max(0.0, lambda(m))) / (2.0 * kPi);
    // scaled to a largest entry of 1 (1 m or 1 rad), so that the modal coordinate is the mode's
    // peak displacement and the solver's absolute tolerance keeps its meaning
    const Eigen::VectorXd v = eig.eigenvectors().col(m);
    Eigen::Index peak = 0;
    v.cwiseAbs().maxCoeff(&peak);
    for (int i = 0; i < ni; ++i) basis.phi(interior[i], 6 + m) = v(i) / v(peak);
  }
  return basis;
}

std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const ModalBasis& basis,
                                                    const std::string& owner) {
  const Eigen::MatrixXd& phi = basis.phi;
  auto data = std::make_shared<FlexibleData>(full);
  FlexibleInvariants& inv = data->inv;
  inv.n = static_cast<int>(phi.cols());
  for (int k = 0; k < 9; ++k) {
    inv.US[k] = full.inv.US[k] * phi;
    // S̄_kl = ∫ρ·S_kᵀ·S_l: S̄_kk symmetric, S̄_lk = S̄_klᵀ (each reduced alike)
    inv.Skl[k] = reduced(full.inv.Skl[k], phi, k % 4 == 0);
  }
  inv.Sbar = full.inv.Sbar * phi;
  inv.mff = reduced(full.inv.mff, phi, true);
  inv.K = reduced(full.inv.K, phi, true);
  if (full.inv.Gr.size() != 0) inv.Gr = full.inv.Gr * phi;
  data->C = reduced(full.C, phi, true);
  for (int k = 0; k < 3; ++k) data->KG[k] = reduced(full.KG[k], phi, true);
  data->u_b = {0, 1, 2};
  data->theta_b = {3, 4, 5};
  data->prepare(owner);
  return data;
}

Eigen::VectorXd modal_coordinates(const FlexibleData& full, const ModalBasis& basis,
                                  const Eigen::VectorXd& q) {
  // frame_b's six values exactly (the static modes' amplitudes are them); the normal modes'
  // amplitudes fit the rest, q − Φ_s·q_b, by mass-weighted least squares
  const Eigen::Index nm = basis.phi.cols() - 6;
  Eigen::VectorXd eta(basis.phi.cols());
  for (int k = 0; k < 3; ++k) {
    eta(k) = q(full.u_b[k]);
    eta(3 + k) = q(full.theta_b[k]);
  }
  const Eigen::MatrixXd normal = basis.phi.rightCols(nm);
  const Eigen::VectorXd rest = q - basis.phi.leftCols(6) * eta.head(6);
  const Eigen::MatrixXd m_normal = full.inv.mff * normal;
  eta.tail(nm) = (normal.transpose() * m_normal).ldlt().solve(m_normal.transpose() * rest);
  return eta;
}

}  // namespace flexframe
