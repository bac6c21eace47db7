#include "flexframe/solver/linear_modes.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flexframe {

std::vector<LinearMode> linear_modes(const Dae& dae, double t, const std::vector<double>& y) {
  const int n = dae.size();
  if (static_cast<int>(y.size()) != n)
    throw std::invalid_argument("linear_modes: y has " + std::to_string(y.size()) +
                                " entries for " + std::to_string(n) + " unknowns");
  if (n == 0) return {};
  Dae::Workspace ws = dae.make_workspace();
  const std::vector<double> yp(n, 0.0);
  std::vector<double> j0(dae.nnz()), j1(dae.nnz());
  dae.jacobian(t, 0.0, y.data(), yp.data(), j0.data(), ws);  // F_y
  dae.jacobian(t, 1.0, y.data(), yp.data(), j1.data(), ws);  // F_y + F_y'
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c)
    for (int k = dae.column_start()[c]; k < dae.column_start()[c + 1]; ++k) {
      A(dae.row_index()[k], c) = j0[k];
      B(dae.row_index()[k], c) = -(j1[k] - j0[k]);
    }
  // rows of very different sizes (E·I next to kinematic rows of 1): each scaled to its largest
  // entry, which changes no eigenvalue
  for (int i = 0; i < n; ++i) {
    const double s = std::max(A.row(i).cwiseAbs().maxCoeff(), B.row(i).cwiseAbs().maxCoeff());
    if (s > 0.0) {
      A.row(i) /= s;
      B.row(i) /= s;
    }
  }
  // shift and invert: with M = (A − σ·B)⁻¹·B, A·v = λ·B·v is M·v = μ·v with μ = 1/(λ − σ).
  // An infinite eigenvalue (an algebraic row) is μ = 0; the lowest frequencies are the largest
  // μ, resolved best. Dense QZ on (A, B) itself did not converge on a 549-unknown slider crank.
  // σ is a real shift no eigenvalue of a mechanism sits at: −1/s, else the next one tried
  Eigen::MatrixXd M;
  double sigma = 0.0;
  for (double shift : {-1.0, -3.7, -0.23, -17.0}) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A - shift * B);
    const double pivot = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    if (!(pivot > 1e-13 * lu.matrixLU().diagonal().cwiseAbs().maxCoeff())) continue;
    M = lu.solve(B);
    sigma = shift;
    break;
  }
  if (M.size() == 0)
    throw std::runtime_error("linear_modes: the linearised DAE is singular at every shift tried");
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("linear_modes: the eigenvalue iteration did not converge (" +
                             std::to_string(n) + " unknowns)");
  std::vector<LinearMode> modes;
  const Eigen::VectorXcd mu = es.eigenvalues();
  // μ at rounding level against M is an infinite λ (the algebraic rows); beyond |λ| = 1e12 /s
  // nothing is a motion (a thin beam's highest FE mode is near 1e6 /s)
  const double mu_floor = 1e-13 * M.cwiseAbs().rowwise().sum().maxCoeff();
  for (int k = 0; k < n; ++k) {
    if (!(std::abs(mu(k)) > mu_floor)) continue;
    const std::complex<double> lambda = sigma + 1.0 / mu(k);
    if (lambda.imag() < 0.0 || !(std::abs(lambda) < 1e12)) continue;
    LinearMode m;
    m.lambda = lambda;
    m.frequency = std::abs(lambda) / (2.0 * 3.14159265358979323846);
    m.damping = std::abs(lambda) > 0.0 ? -lambda.real() / std::abs(lambda) : 0.0;
    modes.push_back(m);
  }
  std::sort(modes.begin(), modes.end(),
            [](const LinearMode& a, const LinearMode& b) { return a.frequency < b.frequency; });
  return modes;
}

}  // namespace flexframe
