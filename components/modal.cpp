#include "flexframe/components/modal.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Φᵀ·A·Φ as FlexibleData stores it; symmetrised when A is symmetric, so that rounding in the
/// products leaves no asymmetry; entries at the rounding level of the products
/// (|r_ij| <= 1e-14·max|r|) are zeros that rounding missed: dropped, so that the pattern does
/// not depend on the platform's rounding.
SparseMatrixd reduced(const SparseMatrixd& a, const SparseMatrixd& phi, bool symmetric) {
  if (a.size() == 0) return a;
  SparseMatrixd r = SparseMatrixd(phi.transpose()) * (a * phi);
  if (symmetric) r = 0.5 * (r + SparseMatrixd(r.transpose()));
  double largest = 0.0;
  for (int c = 0; c < r.outerSize(); ++c)
    for (SparseMatrixd::InnerIterator it(r, c); it; ++it)
      largest = std::max(largest, std::abs(it.value()));
  const double floor = 1e-14 * largest;
  r.prune([floor](Eigen::Index, Eigen::Index, double v) { return std::abs(v) > floor; });
  r.makeCompressed();
  return r;
}

}  // namespace

namespace {

/// The body with frame_b held, solved once: the constraint modes and every normal mode.
struct HeldInterior {
  std::vector<int> boundary, interior;  // frame_b's dofs (u_b, θ_b), the rest in order
  Eigen::MatrixXd psi;                  // ni × 6: q_i = −K_ii⁻¹·K_ib
  Eigen::VectorXd lambda;               // ω² ascending
  Eigen::MatrixXd vectors;              // ni × ni, M_ii-normalised
};

HeldInterior held_interior(const FlexibleData& full, const std::string& owner) {
  const int n = full.inv.n;
  HeldInterior h;
  h.boundary.assign(full.u_b.begin(), full.u_b.end());
  h.boundary.insert(h.boundary.end(), full.theta_b.begin(), full.theta_b.end());
  std::vector<int> interior_of(n, -1), boundary_of(n, -1);
  for (int k = 0; k < 6; ++k) boundary_of[h.boundary[k]] = k;
  for (int j = 0; j < n; ++j)
    if (boundary_of[j] < 0) {
      interior_of[j] = static_cast<int>(h.interior.size());
      h.interior.push_back(j);
    }
  const int ni = static_cast<int>(h.interior.size());
  // K_ii, K_ib, M_ii from the sparse matrices
  std::vector<Eigen::Triplet<double>> kii, mii;
  Eigen::MatrixXd kib = Eigen::MatrixXd::Zero(ni, 6);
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
  if (ni == 0) {  // frame_b's six dofs are all (a single beam element): no interior
    h.psi.resize(0, 6);
    return h;
  }
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(k_ii);
  if (ldlt.info() != Eigen::Success)
    throw ParameterError(owner + ".modes: the stiffness with frame_b held is singular");
  h.psi = -ldlt.solve(kib);
  const Eigen::MatrixXd k_dense(k_ii), m_dense(m_ii);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k_dense, m_dense);
  if (eig.info() != Eigen::Success)
    throw ParameterError(owner + ".modes: the eigenvalue problem with frame_b held failed");
  h.lambda = eig.eigenvalues();
  h.vectors = eig.eigenvectors();
  return h;
}

/// The `modes` lowest normal modes, and the rest of a group of equal frequencies (a square
/// section's bending pairs in y and z): the one member kept would lie in a direction that
/// rounding picks and make the beam anisotropic.
int keep_groups_whole(const HeldInterior& h, int modes) {
  const int ni = static_cast<int>(h.lambda.size());
  int kept = modes;
  while (kept > 0 && kept < ni &&
         h.lambda(kept) - h.lambda(kept - 1) <= 1e-8 * std::abs(h.lambda(kept)))
    ++kept;
  return kept;
}

double hertz(double lambda) {
  return std::sqrt(std::max(0.0, lambda)) / (2.0 * kPi);
}

/// The basis of the six constraint modes and the `kept` lowest normal modes.
ModalBasis basis_of(const FlexibleData& full, const HeldInterior& h, int kept) {
  const int n = full.inv.n, ni = static_cast<int>(h.interior.size());
  ModalBasis basis;
  basis.phi = Eigen::MatrixXd::Zero(n, 6 + kept);
  for (int k = 0; k < 6; ++k) {
    basis.phi(h.boundary[k], k) = 1.0;
    for (int i = 0; i < ni; ++i) basis.phi(h.interior[i], k) = h.psi(i, k);
  }
  basis.frequencies.resize(kept);
  for (int m = 0; m < kept; ++m) {
    basis.frequencies(m) = hertz(h.lambda(m));
    // scaled to a largest entry of 1 (1 m or 1 rad), so that the modal coordinate is the mode's
    // peak displacement and the solver's absolute tolerance keeps its meaning
    const Eigen::VectorXd v = h.vectors.col(m);
    Eigen::Index peak = 0;
    v.cwiseAbs().maxCoeff(&peak);
    for (int i = 0; i < ni; ++i) basis.phi(h.interior[i], 6 + m) = v(i) / v(peak);
  }
  return basis;
}

std::string short_number(double v) {
  std::ostringstream s;
  s << std::setprecision(2) << v;
  return s.str();
}

}  // namespace

TruncationCheck::TruncationCheck(const FlexibleData& full) : K_(full.inv.K), mff_(full.inv.mff) {
  const FlexibleInvariants& I = full.inv;
  const int n = I.n;
  for (int k = 0; k < 3; ++k) {
    tip_[k] = full.u_b[k];
    tip_[3 + k] = full.theta_b[k];
  }
  const double length = full.p0_b.norm() > 0.0 ? full.p0_b.norm() : 1.0;
  w_ << 1.0, 1.0, 1.0, length, length, length;
  // the load cases: frame_b's six unit loads, then the inertia loads of α and ż along each axis
  // (the elastic residual's ∫ρ·Sᵀ·ā for ā = α, and ā = ż × ū0 with G_r's rotary term)
  loads_ = Eigen::MatrixXd::Zero(n, 12);
  for (int k = 0; k < 6; ++k) loads_(tip_[k], k) = 1.0;
  for (int k = 0; k < 3; ++k) {
    loads_.col(6 + k) = I.Sbar.row(k).transpose();
    const Mat3d z = skew<double>(Vec3d::Unit(k));
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    for (int l = 0; l < 3; ++l)
      for (int m = 0; m < 3; ++m) f += z(l, m) * I.US[3 * m + l].transpose();
    if (I.Gr.size() != 0) f += I.Gr.row(k).transpose();
    loads_.col(9 + k) = f;
  }
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(I.K);
  if (ldlt.info() != Eigen::Success)
    throw ParameterError("modes = auto: the body's stiffness with frame_a clamped is singular");
  static_full_ = ldlt.solve(loads_);
  tip_full_.resize(6, loads_.cols());
  for (int k = 0; k < 6; ++k) tip_full_.row(k) = w_(k) * static_full_.row(tip_[k]);
  energy_full_ = loads_.cwiseProduct(static_full_).colwise().sum().transpose();  // ‖u‖²_K
  // each case's scale: the largest tip response in its family (the three forces, the three
  // torques, the three accelerations, the three angular accelerations), so that the axial tip
  // displacement, a thousandth of the bending one under the same force, is not asked to be
  // resolved to mode_tol of itself
  scale_.resize(loads_.cols());
  energy_scale_.resize(loads_.cols());
  for (Eigen::Index c = 0; c < loads_.cols(); ++c) {
    const Eigen::Index first = 3 * (c / 3);
    scale_(c) = tip_full_.middleCols(first, 3).colwise().norm().maxCoeff();
    energy_scale_(c) = energy_full_.segment(first, 3).maxCoeff();
  }
  // the body's own modes, frame_b free, in groups of equal frequency (a square section's
  // bending pairs come out in a direction rounding picks: a group's share, MAC and damping are
  // taken so that they do not depend on it)
  const Eigen::MatrixXd k_dense(I.K), m_dense(I.mff);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k_dense, m_dense);
  const Eigen::MatrixXd& phi = eig.eigenvectors();  // mass-normalised
  const Eigen::VectorXd omega = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  m_phi_ = I.mff * phi;
  const Eigen::MatrixXd participation = phi.transpose() * loads_;  // φ_jᵀ·f
  for (int j = 0; j < n;) {
    int size = 1;
    while (j + size < n && omega(j + size) - omega(j) <= 1e-8 * omega(j + size)) ++size;
    Group g;
    g.first = j;
    g.size = size;
    g.omega = omega.segment(j, size).mean();
    if (g.omega > 0.0) {
      // ζ_j = φ_jᵀ·C·φ_j / (2·ω_j), the group's mean
      double zeta = 0.0;
      if (full.C.size() != 0)
        for (int i = j; i < j + size; ++i)
          zeta += phi.col(i).dot(full.C * phi.col(i)) / (2.0 * g.omega * size);
      g.overshoot = zeta < 1.0 ? std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)) : 0.0;
      // the phase a frequency error acts over: max over t of ω·t·e^(−ζ·ω·t) = 1/(e·ζ), an
      // undamped mode taken to ring for kRingingPeriods periods
      g.span =
          std::min(1.0 / (std::exp(1.0) * std::max(zeta, 1e-300)), 2.0 * kPi * kRingingPeriods);
      // the group's part of each case's static tip response: Σ_j tip_j·(φ_jᵀ·f)/ω²
      for (Eigen::Index c = 0; c < loads_.cols(); ++c) {
        if (!(scale_(c) > 0.0)) continue;
        Eigen::Matrix<double, 6, 1> tip = Eigen::Matrix<double, 6, 1>::Zero();
        for (int i = j; i < j + size; ++i)
          for (int k = 0; k < 6; ++k) tip(k) += w_(k) * phi(tip_[k], i) * participation(i, c);
        g.share = std::max(g.share, tip.norm() / (g.omega * g.omega * scale_(c)));
      }
    }
    if (g.share > 0.0) groups_.push_back(g);
    j += size;
  }
}

TruncationEstimate TruncationCheck::estimate(const Eigen::MatrixXd& phi) const {
  const Eigen::MatrixXd k = phi.transpose() * (K_ * phi), m = phi.transpose() * (mff_ * phi);
  TruncationEstimate e;
  // static correction: the energy-norm error of the reduced static responses, ‖u − Φ·η‖_K
  // (formed from the difference: fᵀ·u − fᵀ·u_r, equal in exact arithmetic for Galerkin's η,
  // would leave a floor of √(rounding) ≈ 1e-6)
  const Eigen::MatrixXd eta = k.ldlt().solve(phi.transpose() * loads_);
  const Eigen::MatrixXd d = static_full_ - phi * eta;
  const Eigen::MatrixXd k_d = K_ * d;
  for (Eigen::Index c = 0; c < loads_.cols(); ++c) {
    if (!(energy_scale_(c) > 0.0)) continue;
    const double missing = std::max(0.0, d.col(c).dot(k_d.col(c)));
    e.static_error = std::max(e.static_error, std::sqrt(missing / energy_scale_(c)));
  }
  // frequency: each group of the full body's modes against the reduced group that carries
  // most of it (the modal assurance criterion, mass-normalised both, averaged over the group)
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k, m);
  const Eigen::VectorXd reduced = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::MatrixXd overlap = m_phi_.transpose() * (phi * eig.eigenvectors());  // N × r
  const Eigen::Index r = reduced.size();
  std::vector<Eigen::Index> start;  // reduced groups of equal frequency, 1e-6
  for (Eigen::Index i = 0; i < r; ++i)
    if (i == 0 || reduced(i) - reduced(i - 1) > 1e-6 * reduced(i)) start.push_back(i);
  start.push_back(r);
  double worst = 0.0;
  for (const Group& g : groups_) {
    double mac = 0.0, epsilon = 1.0;
    for (std::size_t h = 0; h + 1 < start.size(); ++h) {
      double sum = 0.0;
      for (int j = g.first; j < g.first + g.size; ++j)
        for (Eigen::Index i = start[h]; i < start[h + 1]; ++i) sum += overlap(j, i) * overlap(j, i);
      sum /= g.size;
      if (sum > mac) {
        mac = sum;
        epsilon = std::abs(reduced(start[h]) - g.omega) / g.omega;
      }
    }
    // a frequency error drifts the phase of the group's oscillation over its span, a shape
    // error leaves part of its oscillation out; either at most twice its share
    const double contribution =
        g.share * std::min(2.0, epsilon * g.span + g.overshoot * std::max(0.0, 1.0 - mac));
    e.frequency_error += contribution;
    if (contribution > worst) {
      worst = contribution;
      e.worst_mode = g.first;
      e.worst_frequency = g.omega / (2.0 * kPi);
    }
  }
  return e;
}

ModeSelection mode_selection(int modes, double f_max, double mode_tol, const std::string& owner) {
  const std::string given = modes == kAutoModes ? "auto" : std::to_string(modes);
  if (modes < 0 && modes != kAutoModes)
    throw ParameterError(
        owner + ".modes: must be 0 (no modal reduction), at least 1, or auto, got " + given);
  if (modes != 0 && f_max != 0.0)
    throw ParameterError(owner + ".f_max: give either modes or f_max, not both (modes " + given +
                         ", f_max " + exact_text(f_max) + " Hz)");
  ModeSelection s;
  if (modes == kAutoModes)
    s.tol = mode_tol;
  else if (modes > 0)
    s.count = modes;
  else
    s.f_max = f_max;
  return s;
}

std::string modal_note(const std::string& owner, const ModalBasis& basis) {
  std::ostringstream s;
  s << owner << ": modal, 6 static modes of frame_b + " << basis.frequencies.size()
    << " normal modes with frame_b held";
  if (basis.frequencies.size() > 0) {
    s << " (" << std::setprecision(4);
    for (Eigen::Index m = 0; m < basis.frequencies.size(); ++m)
      s << (m ? ", " : "") << basis.frequencies(m);
    s << " Hz)";
  }
  s << "; " << basis.choice;
  return s.str();
}

ModalBasis craig_bampton_basis(const FlexibleData& full, int modes, const std::string& owner) {
  if (modes < 1)
    throw ParameterError(owner + ".modes: must be between 1 and " + std::to_string(full.inv.n - 6) +
                         " (the beam's deformation dofs less frame_b's six), got " +
                         std::to_string(modes));
  ModeSelection s;
  s.count = modes;
  return craig_bampton_basis(full, s, owner);
}

ModalBasis craig_bampton_basis(const FlexibleData& full, const ModeSelection& selection,
                               const std::string& owner) {
  const int n = full.inv.n, most = n - 6;
  const int given = (selection.count != 0) + (selection.f_max != 0.0) + (selection.tol != 0.0);
  if (given != 1)
    throw ParameterError(owner + ".modes: give one of modes = n, f_max or modes = auto with " +
                         "mode_tol (modes " + std::to_string(selection.count) + ", f_max " +
                         exact_text(selection.f_max) + ", mode_tol " + exact_text(selection.tol) +
                         ")");
  if (selection.count != 0 && (selection.count < 1 || selection.count > most))
    throw ParameterError(owner + ".modes: must be between 1 and " + std::to_string(most) +
                         " (the beam's deformation dofs less frame_b's six), got " +
                         std::to_string(selection.count));
  if (selection.f_max != 0.0 && !(selection.f_max > 0.0 && std::isfinite(selection.f_max)))
    throw ParameterError(owner + ".f_max: must be a positive finite frequency [Hz], got " +
                         exact_text(selection.f_max));
  if (selection.tol != 0.0 && !(selection.tol > 0.0 && selection.tol < 1.0))
    throw ParameterError(owner + ".mode_tol: must lie in (0, 1), got " + exact_text(selection.tol));
  const HeldInterior h = held_interior(full, owner);
  const int ni = static_cast<int>(h.lambda.size());
  if (selection.count != 0) {
    ModalBasis b = basis_of(full, h, keep_groups_whole(h, selection.count));
    b.choice = "modes = " + std::to_string(selection.count);
    return b;
  }
  if (selection.f_max != 0.0) {
    int kept = 0;
    while (kept < ni && hertz(h.lambda(kept)) <= selection.f_max) ++kept;
    ModalBasis b = basis_of(full, h, keep_groups_whole(h, kept));
    b.choice = "f_max = " + exact_text(selection.f_max) + " Hz";
    return b;
  }
  // auto: the fewest normal modes (groups whole) meeting both criteria
  const TruncationCheck check(full);
  ModalBasis b;
  for (int asked = 0, kept = 0; asked <= ni; asked = kept + 1) {  // from the static modes alone
    kept = keep_groups_whole(h, asked);
    b = basis_of(full, h, kept);
    b.estimate = check.estimate(b.phi);
    if (b.estimate.static_error <= selection.tol && b.estimate.frequency_error <= selection.tol)
      break;
  }
  b.choice = "modes = auto, mode_tol " + exact_text(selection.tol) + ": static correction " +
             short_number(b.estimate.static_error) + ", frequency " +
             short_number(b.estimate.frequency_error);
  if (b.estimate.worst_mode >= 0) {
    std::ostringstream worst;
    worst << std::setprecision(4) << b.estimate.worst_frequency;
    b.choice += " (largest from the free-tip mode " + std::to_string(b.estimate.worst_mode + 1) +
                ", " + worst.str() + " Hz)";
  }
  if (b.phi.cols() - 6 == ni) b.choice += "; every normal mode was needed";
  return b;
}

SparseMatrixd static_condensation_basis(const FlexibleData& full, const std::vector<int>& condensed,
                                        const std::string& owner) {
  const int n = full.inv.n;
  std::vector<int> condensed_of(n, -1), retained;
  for (int c : condensed) {
    if (c < 0 || c >= n || condensed_of[c] >= 0)
      throw ParameterError(owner + ".quasi_static: dof " + std::to_string(c) +
                           " is outside the body or given twice");
    condensed_of[c] = 0;
  }
  for (int k = 0; k < 3; ++k)
    for (int b : {full.u_b[k], full.theta_b[k]})
      if (condensed_of[b] >= 0)
        throw ParameterError(owner + ".quasi_static: frame_b's dof " + std::to_string(b) +
                             " cannot be condensed (it carries the port)");
  retained.assign(full.u_b.begin(), full.u_b.end());
  retained.insert(retained.end(), full.theta_b.begin(), full.theta_b.end());
  std::vector<bool> is_b(n, false);
  for (int b : retained) is_b[b] = true;
  for (int j = 0; j < n; ++j)
    if (!is_b[j] && condensed_of[j] < 0) retained.push_back(j);
  int nc = 0;
  std::vector<int> condensed_dof;
  for (int j = 0; j < n; ++j)
    if (condensed_of[j] >= 0) {
      condensed_of[j] = nc++;
      condensed_dof.push_back(j);
    }
  std::vector<int> retained_of(n, -1);
  for (std::size_t r = 0; r < retained.size(); ++r) retained_of[retained[r]] = static_cast<int>(r);
  const int nr = static_cast<int>(retained.size());
  std::vector<Eigen::Triplet<double>> kcc, kcr, phi;
  for (int c = 0; c < n; ++c)
    for (SparseMatrixd::InnerIterator it(full.inv.K, c); it; ++it) {
      const int r = static_cast<int>(it.row());
      if (condensed_of[r] < 0) continue;
      if (condensed_of[c] >= 0)
        kcc.emplace_back(condensed_of[r], condensed_of[c], it.value());
      else
        kcr.emplace_back(condensed_of[r], retained_of[c], it.value());
    }
  for (int r = 0; r < nr; ++r) phi.emplace_back(retained[r], r, 1.0);
  if (nc > 0) {
    SparseMatrixd k_cc(nc, nc), k_cr(nc, nr);
    k_cc.setFromTriplets(kcc.begin(), kcc.end());
    k_cr.setFromTriplets(kcr.begin(), kcr.end());
    Eigen::SimplicialLDLT<SparseMatrixd> ldlt(k_cc);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0))
      throw ParameterError(owner +
                           ".quasi_static: the stiffness of the condensed dofs is not positive "
                           "definite");
    // only the retained dofs the condensed ones are coupled to get a response (a beam's axial
    // and torsion dofs: frame_b's two), so Φ stays sparse
    for (int r = 0; r < nr; ++r) {
      if (k_cr.col(r).nonZeros() == 0) continue;
      const Eigen::VectorXd response = -ldlt.solve(Eigen::VectorXd(k_cr.col(r)));
      for (int i = 0; i < nc; ++i)
        if (response(i) != 0.0) phi.emplace_back(condensed_dof[i], r, response(i));
    }
  }
  SparseMatrixd basis(n, nr);
  basis.setFromTriplets(phi.begin(), phi.end());
  return basis;
}

Eigen::VectorXd lowest_frequencies(const SparseMatrixd& K, const SparseMatrixd& M, int count) {
  const Eigen::Index n = K.rows();
  if (count < 1 || count > n)
    throw ParameterError("lowest_frequencies: asks for " + std::to_string(count) + " of " +
                         std::to_string(n) + " frequencies");
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(K);
  if (ldlt.info() != Eigen::Success)
    throw ParameterError("lowest_frequencies: the stiffness is singular");
  // a block wider than asked converges at the rate λ_count / λ_(block + 1) per iteration
  const Eigen::Index block = std::min<Eigen::Index>(n, std::max(2 * count, count + 8));
  Eigen::MatrixXd x(n, block);
  for (Eigen::Index j = 0; j < block; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      x(i, j) = std::cos(0.7 * static_cast<double>(i + 1) * static_cast<double>(j + 1)) + (i == j);
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(count, INFINITY), lambda;
  for (int iteration = 0; iteration < 500; ++iteration) {
    const Eigen::MatrixXd y = ldlt.solve(M * x);
    const Eigen::MatrixXd ky = y.transpose() * (K * y), my = y.transpose() * (M * y);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (ky + ky.transpose()),
                                                                  0.5 * (my + my.transpose()));
    lambda = eig.eigenvalues().head(count);
    x = y * eig.eigenvectors();
    if (((lambda - previous).cwiseAbs().array() <= 1e-12 * lambda.cwiseAbs().array()).all()) break;
    previous = lambda;
  }
  return lambda.cwiseMax(0.0).cwiseSqrt() / (2.0 * kPi);
}

std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const ModalBasis& basis,
                                                    const std::string& owner) {
  return reduce_to_modes(full, SparseMatrixd(basis.phi.sparseView(0.0, 0.0)), owner);
}

std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const SparseMatrixd& phi,
                                                    const std::string& owner) {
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
  if (!full.nodes.x0.empty()) data->nodes.shape = full.nodes.shape * phi;  // the nodes follow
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
  if (nm == 0) return eta;  // static modes only (f_max below every normal mode)
  const Eigen::MatrixXd normal = basis.phi.rightCols(nm);
  const Eigen::VectorXd rest = q - basis.phi.leftCols(6) * eta.head(6);
  const Eigen::MatrixXd m_normal = full.inv.mff * normal;
  eta.tail(nm) = (normal.transpose() * m_normal).ldlt().solve(m_normal.transpose() * rest);
  return eta;
}

}  // namespace flexframe
