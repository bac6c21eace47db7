#include "components/flexible_body.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace flexframe {

namespace {

/// Largest |a_ij| (0 for a matrix without entries).
double max_abs(const SparseMatrixd& a) {
  double m = 0.0;
  for (int c = 0; c < a.outerSize(); ++c)
    for (SparseMatrixd::InnerIterator it(a, c); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}

/// Without exact zeros, compressed: the form multiply_add() reads.
void tidy(SparseMatrixd& a) {
  a.prune([](Eigen::Index, Eigen::Index, double v) { return v != 0.0; });
  a.makeCompressed();
}

}  // namespace

void FlexibleData::prepare(const std::string& owner) {
  const int n = inv.n;
  auto fail = [&](const std::string& what) {
    throw ParameterError(owner + ".data: " + what + " (N = " + std::to_string(n) + ")");
  };
  if (n < 6) fail("needs at least the six deformation dofs of frame_b");
  if (inv.Sbar.rows() != 3 || inv.Sbar.cols() != n) fail("Sbar must be 3 x N");
  if (inv.K.rows() != n || inv.K.cols() != n || inv.mff.rows() != n || inv.mff.cols() != n)
    fail("K and m_ff must be N x N");
  if (C.size() == 0) C = SparseMatrixd(n, n);
  if (inv.Gr.size() == 0) inv.Gr = Eigen::MatrixXd::Zero(3, n);
  if (inv.Gr.rows() != 3 || inv.Gr.cols() != n) fail("Gr must be 3 x N");
  if (C.rows() != n || C.cols() != n) fail("C must be N x N");
  for (int k = 0; k < 9; ++k)
    if (inv.US[k].size() != n || inv.Skl[k].rows() != n || inv.Skl[k].cols() != n)
      fail("US_kl must be 1 x N and S_kl N x N");
  for (int k = 0; k < 3; ++k)
    if (u_b[k] < 0 || u_b[k] >= n || theta_b[k] < 0 || theta_b[k] >= n)
      fail("frame_b's dof indices must lie in 0 .. N-1");
  const bool stiffening = KG[0].size() != 0 || KG[1].size() != 0 || KG[2].size() != 0;
  for (auto& k : KG) {
    if (!stiffening) break;
    if (k.rows() != n || k.cols() != n) fail("KG[0..2] must all be N x N (or all empty)");
    if (max_abs(SparseMatrixd(k - SparseMatrixd(k.transpose()))) > 1e-12 * (1.0 + max_abs(k)))
      fail("KG must be symmetric");
  }
  const double scale = 1.0 + max_abs(inv.K);
  if (max_abs(SparseMatrixd(inv.K - SparseMatrixd(inv.K.transpose()))) > 1e-12 * scale)
    fail("K must be symmetric");
  if (!(inv.m >= 0.0)) fail("mass must not be negative");
  for (auto& s : inv.Skl) tidy(s);
  tidy(inv.mff);
  tidy(inv.K);
  tidy(C);
  for (auto& k : KG) tidy(k);
}

FlexibleBody::FlexibleBody(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  potential_root(frame_a);
  edge(frame_a, frame_b);
}

void FlexibleBody::declare(Declaration& d) {
  if (!p_.data) throw ParameterError(name() + ".data: no flexible-body data given");
  const int n = p_.data->inv.n;
  auto start = [&](const Eigen::VectorXd& v, const char* what) {
    if (v.size() == 0) return Eigen::VectorXd(Eigen::VectorXd::Zero(n));
    if (v.size() != n)
      throw ParameterError(name() + "." + what + ": needs " + std::to_string(n) + " values (" +
                           std::to_string(v.size()) + ")");
    return v;
  };
  const Eigen::VectorXd q0 = start(p_.q_start, "q_start"), qd0 = start(p_.qd_start, "qd_start");
  g_ = d.gravity();
  if (d.root()) root_ = declare_root(d, *this, p_.start);
  q_ = Var{-1};
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("q[" + std::to_string(i + 1) + "]", "m|rad", q0(i), true);
    if (i == 0) q_ = v;
  }
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("qd[" + std::to_string(i + 1) + "]", "m/s|rad/s", qd0(i), true);
    if (i == 0) qd_ = v;
  }
  const FlexibleData& D = *p_.data;
  Vec3d u0, th0;
  for (int k = 0; k < 3; ++k) u0(k) = q0(D.u_b[k]), th0(k) = q0(D.theta_b[k]);
  u_out_ = d.variables<3>("u_b", "m", u0);
  theta_out_ = d.variables<3>("theta_b", "rad", th0);
  kin_b_ = declare_frame_equations(d, "kin");
  f_ = d.equations("balance.f", 3, EqKind::kFlow);
  t_ = d.equations("balance.t", 3, EqKind::kFlow);
  der_q_ = d.equations("der_q", n, EqKind::kInternal);
  elastic_ = d.equations("elastic", n, EqKind::kInternal);
  out_u_ = d.equations("out_u_b", 3, EqKind::kInternal);
  out_theta_ = d.equations("out_theta_b", 3, EqKind::kInternal);
  const std::size_t size = (3 + 9 + 9 + 1) * static_cast<std::size_t>(n);
  scratch_d_.assign(size, 0.0);
  scratch_dual_.assign(size, Dual(0.0));
  scratch_dep_.assign(size, Dep(0.0));
}

}  // namespace flexframe
