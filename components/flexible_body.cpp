#include "components/flexible_body.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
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

/// Declares a joint's 30 variables, laid out and named as a Frame's ("joint[1].r_0[1]", ...):
/// potentials starting at rest with T = I, as the assembler starts a node's; returns the first.
int declare_joint(Declaration& d, const std::string& name) {
  const Vars<3> r_0 = d.variables<3>(name + ".r_0", "m", Vec3d::Zero());
  for (int i = 1; i <= 3; ++i)
    for (int k = 1; k <= 3; ++k)
      d.variable(name + ".R.T[" + std::to_string(i) + "," + std::to_string(k) + "]", "1",
                 i == k ? 1.0 : 0.0);
  d.variables<3>(name + ".v_0", "m/s", Vec3d::Zero());
  d.variables<3>(name + ".w", "rad/s", Vec3d::Zero());
  d.variables<3>(name + ".a_0", "m/s2", Vec3d::Zero());
  d.variables<3>(name + ".z", "rad/s2", Vec3d::Zero());
  d.variables<3>(name + ".f", "N", Vec3d::Zero());
  d.variables<3>(name + ".t", "N.m", Vec3d::Zero());
  return r_0.local;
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
  require(p_.segments >= 1, *this, "segments", "must be at least 1", p_.segments);
  const int n = p_.data->inv.n, n_seg = p_.segments;
  auto start = [&](const Eigen::VectorXd& v, const char* what) {
    if (v.size() == 0) return Eigen::VectorXd(Eigen::VectorXd::Zero(n * n_seg));
    if (v.size() != n * n_seg)
      throw ParameterError(name() + "." + what + ": needs " + std::to_string(n * n_seg) +
                           " values, N = " + std::to_string(n) + " per segment (" +
                           std::to_string(v.size()) + ")");
    return v;
  };
  const Eigen::VectorXd q0 = start(p_.q_start, "q_start"), qd0 = start(p_.qd_start, "qd_start");
  g_ = d.gravity();
  if (d.root()) root_ = declare_root(d, *this, p_.start);
  const FlexibleData& D = *p_.data;
  segments_.assign(n_seg, Segment{});
  joints_.clear();
  for (int j = 0; j < n_seg; ++j) {
    // n = 1 keeps the plain names: q[1], kin.r_0[1]; else segment[j].q[1], segment[j].kin.r_0[1]
    const std::string pre = n_seg == 1 ? "" : "segment[" + std::to_string(j + 1) + "].";
    Segment& s = segments_[j];
    for (int i = 0; i < n; ++i) {
      const Var v =
          d.variable(pre + "q[" + std::to_string(i + 1) + "]", "m|rad", q0(j * n + i), true);
      if (i == 0) s.q = v;
    }
    for (int i = 0; i < n; ++i) {
      const Var v =
          d.variable(pre + "qd[" + std::to_string(i + 1) + "]", "m/s|rad/s", qd0(j * n + i), true);
      if (i == 0) s.qd = v;
    }
    Vec3d u0, th0;
    for (int k = 0; k < 3; ++k) u0(k) = q0(j * n + D.u_b[k]), th0(k) = q0(j * n + D.theta_b[k]);
    s.u_out = d.variables<3>(pre + "u_b", "m", u0);
    s.theta_out = d.variables<3>(pre + "theta_b", "rad", th0);
    if (j + 1 < n_seg) joints_.push_back(declare_joint(d, "joint[" + std::to_string(j + 1) + "]"));
    s.kin_b = declare_frame_equations(d, pre + "kin");
    s.f = d.equations(pre + "balance.f", 3, EqKind::kFlow);
    s.t = d.equations(pre + "balance.t", 3, EqKind::kFlow);
    s.der_q = d.equations(pre + "der_q", n, EqKind::kInternal);
    s.elastic = d.equations(pre + "elastic", n, EqKind::kInternal);
    s.out_u = d.equations(pre + "out_u_b", 3, EqKind::kInternal);
    s.out_theta = d.equations(pre + "out_theta_b", 3, EqKind::kInternal);
  }
  if (n_seg > 1) {
    u_out_ = d.variables<3>("u_b", "m", Vec3d::Zero());
    theta_out_ = d.variables<3>("theta_b", "rad", Vec3d::Zero());
    out_u_ = d.equations("out_u_b", 3, EqKind::kInternal);
    out_theta_ = d.equations("out_theta_b", 3, EqKind::kInternal);
  }
  energy_vars_.local = d.variable("E_kin", "J", 0.0).local;
  d.variable("E_el", "J", 0.0);
  d.variable("E_pot", "J", 0.0);
  energy_ = d.equations("energy", 3, EqKind::kInternal);
  const std::size_t size = (3 + 9 + 9 + 1) * static_cast<std::size_t>(n);
  scratch_d_.assign(size, 0.0);
  scratch_dual_.assign(size, Dual(0.0));
  scratch_dep_.assign(size, Dep(0.0));
}

void FlexibleBody::check_solution(const double* y, std::vector<std::string>& warnings) const {
  const FlexibleData& D = *p_.data;
  double worst = 0.0;
  int where = 0;
  for (int j = 0; j < p_.segments; ++j) {
    Vec3d th;
    for (int k = 0; k < 3; ++k) th(k) = y[segments_[j].q.local + D.theta_b[k]];
    if (th.norm() > worst) worst = th.norm(), where = j;
  }
  if (!(worst > kRotationLimit)) return;
  // a segment's rotation falls about like 1/segments
  const int needed =
      std::max(p_.segments + 1, static_cast<int>(std::ceil(p_.segments * worst / kRotationLimit)));
  std::ostringstream s;
  s << std::setprecision(3) << name() << ": elastic rotation " << worst << " rad between "
    << (p_.segments == 1 ? std::string("frame_a and frame_b")
                         : "the ends of segment[" + std::to_string(where + 1) + "]")
    << " exceeds " << kRotationLimit
    << " rad, where the linear FFRF beam is valid; use --set segments=n (n >= " << needed
    << " here)";
  warnings.push_back(s.str());
}

}  // namespace flexframe
