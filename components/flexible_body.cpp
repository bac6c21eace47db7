#include "flexframe/components/flexible_body.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "flexframe/core/errors.hpp"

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
  if (!nodes.x0.empty() && (nodes.shape.rows() != 6 * static_cast<Eigen::Index>(nodes.x0.size()) ||
                            nodes.shape.cols() != n))
    fail("nodes.shape must be 6·K x N for K nodes");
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
  if (massless) {  // the massless form reads K and C alone
    bool none = inv.m == 0.0 && inv.U.isZero(0.0) && inv.Ukl.isZero(0.0) && inv.Jr.isZero(0.0) &&
                inv.Sbar.isZero(0.0) && inv.Gr.isZero(0.0) && inv.mff.nonZeros() == 0 &&
                !stiffening;
    for (int k = 0; k < 9; ++k) none = none && inv.US[k].isZero(0.0) && inv.Skl[k].nonZeros() == 0;
    if (!none) fail("massless data must have no inertia invariant and no geometric stiffness");
  }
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
  massless_ = Massless{};
  if (d.wants_flow_rates(frame_a) || d.wants_flow_rates(frame_b))
    return declare_massless(d, q0, qd0);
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
  dense_eqs_.clear();
  for (const Segment& s : segments_)
    for (const Eqs& e : {s.f, s.t})
      for (int k = 0; k < 3; ++k) dense_eqs_.push_back(e.offset + k);
  for (int k = 0; k < 3; ++k) dense_eqs_.push_back(energy_.offset + k);
}

void FlexibleBody::declare_massless(Declaration& d, const Eigen::VectorXd& q0,
                                    const Eigen::VectorXd& qd0) {
  // the assembler asks only a massless body that is not a root, at one of its ends
  const FlexibleData& D = *p_.data;
  const int n = D.inv.n;
  const bool damped = D.C.nonZeros() > 0;
  massless_.on = true;
  segments_.assign(1, Segment{});
  joints_.clear();
  Segment& s = segments_[0];
  // undamped, q follows the load at every instant (algebraic); damped, C·q̇ = Q_b − K·q
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("q[" + std::to_string(i + 1) + "]", "m|rad", q0(i), damped);
    if (i == 0) s.q = v;
  }
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("qd[" + std::to_string(i + 1) + "]", "m/s|rad/s", qd0(i));
    if (i == 0) s.qd = v;
  }
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("qdd[" + std::to_string(i + 1) + "]", "m/s2|rad/s2", 0.0);
    if (i == 0) massless_.qdd = v;
  }
  Vec3d u0, th0;
  for (int k = 0; k < 3; ++k) u0(k) = q0(D.u_b[k]), th0(k) = q0(D.theta_b[k]);
  s.u_out = d.variables<3>("u_b", "m", u0);
  s.theta_out = d.variables<3>("theta_b", "rad", th0);
  massless_.rates_a = d.flow_rates(frame_a);
  massless_.rates_b = d.flow_rates(frame_b);
  s.kin_b = declare_frame_equations(d, "kin");
  s.f = d.equations("balance.f", 3, EqKind::kFlow);
  s.t = d.equations("balance.t", 3, EqKind::kFlow);
  massless_.der_f = d.equations("der(balance.f)", 3, EqKind::kFlow);
  massless_.der_t = d.equations("der(balance.t)", 3, EqKind::kFlow);
  massless_.der2_f = d.equations("der(der(balance.f))", 3, EqKind::kFlow);
  massless_.der2_t = d.equations("der(der(balance.t))", 3, EqKind::kFlow);
  if (damped) massless_.der_q = d.equations("der_q", n, EqKind::kInternal);
  s.elastic = d.equations("elastic", n, EqKind::kInternal);
  massless_.der_elastic = d.equations("der(elastic)", n, EqKind::kInternal);
  if (!damped) massless_.der2_elastic = d.equations("der(der(elastic))", n, EqKind::kInternal);
  s.out_u = d.equations("out_u_b", 3, EqKind::kInternal);
  s.out_theta = d.equations("out_theta_b", 3, EqKind::kInternal);
  energy_vars_.local = d.variable("E_kin", "J", 0.0).local;
  d.variable("E_el", "J", 0.0);
  d.variable("E_pot", "J", 0.0);
  energy_ = d.equations("energy", 3, EqKind::kInternal);
  dense_eqs_.clear();
}

void FlexibleBody::describe(std::vector<std::string>& lines) const {
  if (!massless_.on) return;
  const bool damped = massless_.der_q.count > 0;
  const bool at_a = flow_rate_local(frame_a) >= 0, at_b = flow_rate_local(frame_b) >= 0;
  const std::string ends = at_a && at_b ? "frame_a and frame_b" : at_b ? "frame_b" : "frame_a";
  lines.push_back(
      name() + ": massless form (nothing with mass beyond " +
      (at_a && at_b ? std::string("one end") : ends) +
      "): the balance differentiated twice, the elastic equations " + (damped ? "once" : "twice") +
      " (der(elastic)" + (damped ? "" : ", der(der(elastic))") +
      "), in the rates of the cut flows, summed at " + ends + " (der(" + name() +
      (at_b ? ".frame_b" : ".frame_a") + ".f[1]) …); " +
      (damped ? "q a state of C*qd = Q_b - K*q, qd and qdd algebraic" : "q, qd, qdd algebraic"));
}

ScratchSize FlexibleBody::scratch_size() const {
  const auto n = static_cast<std::size_t>(p_.data->inv.n);
  return {kScratchPerDof * n, kScratchDoublesPerDof * n};
}

void FlexibleBody::dense_jacobian(const Eval<double>& x, double* dy, double* dyp) const {
  if (massless_.on) return;  // no dense rows
  const FlexibleData& D = *p_.data;
  const FlexibleInvariants& I = D.inv;
  const int n = I.n, n_loc = n_local(), n_seg = p_.segments;
  constexpr int kA = SegmentIntegrals<double>::kSize;
  // AD inputs of balance(): the integrals, frame_a's 30 values, f_b, t_b, u_t, th
  constexpr int kInputs = kA + FrameLayout::size + 12;
  std::array<double, kInputs> in{};
  std::array<std::array<double, kInputs>, 9> d{};  // ∂(f_res, t_res, energy)/∂input
  const int energy_row = 6 * n_seg;
  for (int k = 0; k < 3; ++k)  // energy residual E − Σ(segment energies): ∂/∂E = 1
    dy[static_cast<std::size_t>(energy_row + k) * n_loc + energy_vars_.local + k] = 1.0;

  // the residual's layout in the scalars (its elastic block unused), the rest in the doubles
  const std::size_t size = kScratchPerDof * static_cast<std::size_t>(n),
                    size_d = kScratchDoublesPerDof * static_cast<std::size_t>(n);
  double* q = x.scratch(size);
  double* qd = q + n;
  double* qdd = qd + n;
  double* w = qdd + n;                     // S_kl·q
  double* v = w + 9 * n;                   // S_kl·qd
  double* wt = x.scratch_doubles(size_d);  // S_klᵀ·q
  double* xt = wt + 9 * n;                 // S_klᵀ·qdd
  double* mqd = xt + 9 * n;                // m_ff·qd
  double* kq = mqd + n;                    // K·q
  // y += Aᵀ·x for a compressed column-major A
  auto multiply_transpose_add = [](const SparseMatrixd& A, const double* x, double* y) {
    for (int c = 0; c < A.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(A, c); it; ++it) y[c] += it.value() * x[it.row()];
  };

  for (int j = 0; j < n_seg; ++j) {
    const Segment& s = segments_[j];
    // segment j + 1 runs from joint j to joint j + 1, as in equations(); a joint's flows act on
    // the next segment, their negative on this one
    const int a_first = j == 0 ? frame_a.local() : joints_[j - 1];
    const int b_first = j == n_seg - 1 ? frame_b.local() : joints_[j];
    const double b_sign = j == n_seg - 1 ? 1.0 : -1.0;
    std::fill(q, q + size, 0.0);
    std::fill(wt, wt + size_d, 0.0);
    for (int i = 0; i < n; ++i) {
      q[i] = x(Var{s.q.local + i});
      qd[i] = x(Var{s.qd.local + i});
      qdd[i] = x.der(Var{s.qd.local + i});
    }
    for (int k = 0; k < 9; ++k) {
      multiply_add(I.Skl[k], q, w + k * n);
      multiply_add(I.Skl[k], qd, v + k * n);
      multiply_transpose_add(I.Skl[k], q, wt + k * n);
      multiply_transpose_add(I.Skl[k], qdd, xt + k * n);
    }
    multiply_add(I.mff, qd, mqd);
    multiply_add(I.K, q, kq);

    // ---- ∂(balance rows, energies)/∂(integrals, frame values): AD over 86 inputs
    SegmentIntegrals<double> A = integrals(q, qd, qdd, w, v);
    int at = 0;
    A.visit([&](double& value) { in[at++] = value; });
    for (int m = 0; m < FrameLayout::size; ++m) in[kA + m] = x(Var{a_first + m});
    for (int k = 0; k < 3; ++k) {
      in[kA + 30 + k] = b_sign * x(Var{b_first + FrameLayout::f + k});
      in[kA + 33 + k] = b_sign * x(Var{b_first + FrameLayout::t + k});
      in[kA + 36 + k] = q[D.u_b[k]];
      in[kA + 39 + k] = q[D.theta_b[k]];
    }
    for (int c0 = 0; c0 < kInputs; c0 += kChunk) {
      std::array<Dual, kInputs> din;
      for (int m = 0; m < kInputs; ++m) {
        din[m] = Dual(in[m]);
        if (m >= c0 && m < c0 + kChunk) din[m].t.d[m - c0] = 1.0;
      }
      SegmentIntegrals<Dual> Ad;
      at = 0;
      Ad.visit([&](Dual& value) { value = din[at++]; });
      FrameValues<Dual> a;
      auto vec = [&](int first) { return Vec3<Dual>(din[first], din[first + 1], din[first + 2]); };
      a.r_0 = vec(kA + FrameLayout::r_0);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.T(r, c) = din[kA + FrameLayout::T + 3 * r + c];
      a.v_0 = vec(kA + FrameLayout::v_0);
      a.w = vec(kA + FrameLayout::w);
      a.a_0 = vec(kA + FrameLayout::a_0);
      a.z = vec(kA + FrameLayout::z);
      a.f = vec(kA + FrameLayout::f);
      a.t = vec(kA + FrameLayout::t);
      Vec3<Dual> f_res, t_res, energy = Vec3<Dual>::Zero();
      balance(Ad, a, vec(kA + 30), vec(kA + 33), vec(kA + 36), vec(kA + 39), f_res, t_res, energy);
      for (int m = c0; m < std::min(c0 + kChunk, kInputs); ++m)
        for (int k = 0; k < 3; ++k) {
          d[k][m] = f_res(k).t.d[m - c0];
          d[3 + k][m] = t_res(k).t.d[m - c0];
          d[6 + k][m] = -energy(k).t.d[m - c0];  // the residual is E − Σ energies
        }
    }

    // ---- chain rule into the local variables
    for (int row = 0; row < 9; ++row) {
      const int dense_row = row < 6 ? 6 * j + row : energy_row + row - 6;
      double* ry = dy + static_cast<std::size_t>(dense_row) * n_loc;
      double* ryp = dyp + static_cast<std::size_t>(dense_row) * n_loc;
      const std::array<double, kInputs>& g = d[row];
      double* dq = ry + s.q.local;      // ∂/∂q
      double* dqd = ry + s.qd.local;    // ∂/∂q̇
      double* dqdd = ryp + s.qd.local;  // ∂/∂q̈ (the derivative of qd)
      for (int m = 0; m < FrameLayout::size; ++m) ry[a_first + m] += g[kA + m];
      for (int k = 0; k < 3; ++k) {
        ry[b_first + FrameLayout::f + k] += b_sign * g[kA + 30 + k];
        ry[b_first + FrameLayout::t + k] += b_sign * g[kA + 33 + k];
        dq[D.u_b[k]] += g[kA + 36 + k];
        dq[D.theta_b[k]] += g[kA + 39 + k];
      }
      for (int k = 0; k < 3; ++k) {
        // St = U + Sbar·q, Sqd = Sbar·q̇, Sqdd = Sbar·q̈, Gqd = Gr·q̇, Gqdd = Gr·q̈
        for (int i = 0; i < n; ++i) {
          dq[i] += g[k] * I.Sbar(k, i);
          dqd[i] += g[3 + k] * I.Sbar(k, i) + g[36 + k] * I.Gr(k, i);
          dqdd[i] += g[6 + k] * I.Sbar(k, i) + g[39 + k] * I.Gr(k, i);
        }
      }
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const int kl = 3 * k + l, lk = 3 * l + k;
          const double cP = g[9 + kl], cD = g[18 + kl], cE = g[27 + kl];
          const Eigen::RowVectorXd& US = I.US[kl];
          const Eigen::RowVectorXd& US_lk = I.US[lk];
          for (int i = 0; i < n; ++i) {
            // P_kl = Ukl + US_kl·q + US_lk·q + qᵀ·S_kl·q
            dq[i] += cP * (US(i) + US_lk(i) + w[kl * n + i] + wt[kl * n + i]);
            // D_kl = US_kl·q̇ + qᵀ·S_kl·q̇
            dq[i] += cD * v[kl * n + i];
            dqd[i] += cD * (US(i) + wt[kl * n + i]);
            // E_kl = US_kl·q̈ + q̈ᵀ·S_lk·q
            dq[i] += cE * xt[lk * n + i];
            dqdd[i] += cE * (US(i) + w[lk * n + i]);
          }
        }
      for (int i = 0; i < n; ++i) {
        dqd[i] += g[42] * mqd[i];  // ½·q̇ᵀ·m_ff·q̇
        dq[i] += g[43] * kq[i];    // ½·qᵀ·K·q
      }
    }
  }
}

void FlexibleBody::check_solution(const Eval<double>& x, std::vector<std::string>& warnings) const {
  const FlexibleData& D = *p_.data;
  double worst = 0.0;
  int where = 0;
  for (int j = 0; j < p_.segments; ++j) {
    Vec3d th;
    for (int k = 0; k < 3; ++k) th(k) = x(Var{segments_[j].q.local + D.theta_b[k]});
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
    << " exceeds " << kRotationLimit << " rad, where the linear FFRF beam is valid; "
    << large_rotation_remedy(needed);
  warnings.push_back(s.str());
}

std::string FlexibleBody::large_rotation_remedy(int needed) const {
  return "split it with the parameter segments (--set segments=n, n >= " + std::to_string(needed) +
         " here)";
}

std::vector<std::string> FlexibleBody::derived_output_names() const {
  std::vector<std::string> names;
  const FlexibleData::Nodes& nodes = p_.data->nodes;
  for (int j = 0; j < p_.segments && !nodes.x0.empty(); ++j) {
    const std::string seg = p_.segments > 1 ? "segment[" + std::to_string(j + 1) + "]." : "";
    for (std::size_t k = 0; k < nodes.x0.size(); ++k) {
      const std::string node = seg + "node[" + std::to_string(k + 1) + "].";
      for (const char* what : {"r_0", "u_0", "theta_0"})
        for (int i = 1; i <= 3; ++i) names.push_back(node + what + "[" + std::to_string(i) + "]");
    }
  }
  return names;
}

void FlexibleBody::derived_outputs(const Eval<double>& x, double* out) const {
  const FlexibleData::Nodes& nodes = p_.data->nodes;
  const int n = p_.data->inv.n;
  Eigen::VectorXd q(n);
  for (int j = 0; j < p_.segments && !nodes.x0.empty(); ++j) {
    // the segment's frame_a: the body's, or the joint before it
    const FrameValues<double> a = frame_values(x, j == 0 ? frame_a.local() : joints_[j - 1]);
    const Segment& s = segments_[static_cast<std::size_t>(j)];
    for (int i = 0; i < n; ++i) q[i] = x(Var{s.q.local + i});
    const Eigen::VectorXd d = nodes.shape * q;
    const Mat3d to_world = a.T.transpose();
    for (std::size_t k = 0; k < nodes.x0.size(); ++k) {
      const Eigen::Index r = 6 * static_cast<Eigen::Index>(k);
      const Vec3d u = to_world * d.segment<3>(r), th = to_world * d.segment<3>(r + 3);
      const Vec3d p = a.r_0 + to_world * nodes.x0[k] + u;
      for (const Vec3d* v : {&p, &u, &th})
        for (int i = 0; i < 3; ++i) *out++ = (*v)(i);
    }
  }
}

}  // namespace flexframe
