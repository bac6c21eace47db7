// components/flexible_body.hpp — a general flexible body in the floating frame of reference
// (thesis §2–4), its inertia described by invariants (components/beam/invariants.hpp).
//
// Frames: frame_a is the body's reference frame (tangent frame: the deformation is measured from
// it), frame_b sits at a body point p0_b whose translation and rotation are deformation dofs.
// Both may stay unconnected (a free end carries no load).
// Kinematic relations: edge frame_a -> frame_b through q; potential root at frame_a.
// Variables: q[1..N], qd[1..N] (differential), u_b[1..3] and theta_b[1..3] (frame_b's
// displacement and small rotation relative to frame_a, resolved in frame_a — the thesis's "local"
// results). As root also r_0, Q, v_0, w_a (components/rigid_body.hpp).
// Equations (2N + 36): 24 kinematic for frame_b, 6 for the balance of the whole body
// (frame_a's flows), N for der(q) = qd, N elastic, 6 outputs; as root 31 more.
//
// The equations are the principle of virtual work with the point acceleration, in frame_a,
//   ā = α + z × ū + ω × (ω × ū) + 2·ω × S·q̇ + S·q̈,   α = T_a·(a_0,a − g),
// for δq (elastic: ∫ρ·Sᵀ·ā + K·q + C·q̇ (+ K_G·q, optional) = Q_b) and for rigid virtual
// motions of the whole body
// (f_a + T_relᵀ·f_b = ∫ρ·ā, t_a + T_relᵀ·t_b + p_b × T_relᵀ·f_b = ∫ρ·ū × ā). Frame_b's pose
// uses the finite relative rotation T_rel = P_z(θ3)·P_y(θ2)·P_x(θ1) of the tip rotations, and its
// flows enter the elastic equations resolved in frame_a with that same T_rel (thesis (42)):
// Q_u = T_relᵀ·f_b is the exact virtual work of the force, Q_θ = T_relᵀ·t_b that of the torque to
// first order in θ. A load fixed in frame_a then gives exactly the linear static solution.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "components/beam/invariants.hpp"
#include "components/frame_equations.hpp"
#include "components/rigid_body.hpp"

namespace flexframe {

/// y += A·x for a compressed column-major A, without allocating (for the residuals). Each y_i
/// receives its terms in increasing column order.
template <class S>
void multiply_add(const SparseMatrixd& A, const S* x, S* y) {
  const double* value = A.valuePtr();
  const int* row = A.innerIndexPtr();
  const int* start = A.outerIndexPtr();
  for (int c = 0; c < A.outerSize(); ++c)
    for (int k = start[c]; k < start[c + 1]; ++k) y[row[k]] += value[k] * x[c];
}

/// y += s·A·x: multiply_add() with a scalar factor that may be an unknown (an AD scalar).
template <class S>
void multiply_add_scaled(const SparseMatrixd& A, const S& s, const S* x, S* y) {
  const double* value = A.valuePtr();
  const int* row = A.innerIndexPtr();
  const int* start = A.outerIndexPtr();
  for (int c = 0; c < A.outerSize(); ++c) {
    const S sx = s * x[c];
    for (int k = start[c]; k < start[c + 1]; ++k) y[row[k]] += value[k] * sx;
  }
}

/// Everything a FlexibleBody needs, shared between components that use the same data.
struct FlexibleData {
  FlexibleInvariants inv;
  SparseMatrixd C;                      ///< damping of the deformation (N × N; empty = none)
  Vec3d p0_b = Vec3d::Zero();           ///< frame_b's origin in frame_a, undeformed [m]
  std::array<int, 3> u_b{}, theta_b{};  ///< dof indices of frame_b's translation and rotation
  /// Geometric stiffness per unit load parameter (N × N each; all empty = none): the elastic
  /// equations gain K_G·q with K_G = N_b·KG[0] + α_x·KG[1] + (ω_y² + ω_z²)·KG[2], where N_b is
  /// the x component of frame_b's force on the body, α = T_a·(a_0 − g) and ω frame_a's angular
  /// velocity, all resolved in frame_a (a body along frame_a's x axis: beam_geometric_stiffness()).
  std::array<SparseMatrixd, 3> KG;
  /// Checks sizes and symmetry; drops exact zeros from the sparse matrices (they would count as
  /// structural dependencies) and compresses them for multiply_add.
  /// @throws ParameterError naming `owner`.
  void prepare(const std::string& owner);
};

class FlexibleBody : public ComponentBase<FlexibleBody> {
 public:
  struct Params {
    std::shared_ptr<const FlexibleData> data;
    Eigen::VectorXd q_start, qd_start;  ///< initial deformation and rate (empty = zero)
    RootStart start;                    ///< initial rigid state, when the body is a root
  };
  FlexibleBody(const std::string& name, const Params& p);
  const char* type() const override { return "FlexibleBody"; }
  bool has_root_start() const override { return !p_.start.is_default(); }
  const FlexibleData& data() const { return *p_.data; }

  Frame frame_a{this, "frame_a", /*optional=*/true};
  Frame frame_b{this, "frame_b", /*optional=*/true};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const;

 protected:
  void declare(Declaration& d) override;
  Params p_;

 private:
  template <class S>
  std::vector<S>& scratch() const;
  Vec3d g_ = Vec3d::Zero();
  Vars<1> q_, qd_;  // first of N
  Vars<3> u_out_, theta_out_;
  FrameEqs kin_b_;
  Eqs f_, t_, der_q_, elastic_, out_u_, out_theta_;
  RootVars root_;
  // scratch for the residual (sized in declare, so evaluation does not allocate); one set per
  // scalar type: a FlexibleBody is evaluated by one thread at a time
  mutable std::vector<double> scratch_d_;
  mutable std::vector<Dual> scratch_dual_;
  mutable std::vector<Dep> scratch_dep_;
};

template <>
inline std::vector<double>& FlexibleBody::scratch<double>() const {
  return scratch_d_;
}
template <>
inline std::vector<Dual>& FlexibleBody::scratch<Dual>() const {
  return scratch_dual_;
}
template <>
inline std::vector<Dep>& FlexibleBody::scratch<Dep>() const {
  return scratch_dep_;
}

template <class S>
void FlexibleBody::equations(const Eval<S>& x, Residual<S>& r) const {
  const FlexibleData& D = *p_.data;
  const FlexibleInvariants& I = D.inv;
  const int n = I.n;
  if (is_root()) root_equations(x, r, root_, frame_a);

  // scratch: q, qd, qdd, then S_kl·q (9), S_kl·qd (9), generalised forces
  std::vector<S>& buf = scratch<S>();
  for (S& v : buf) v = S(0.0);
  S* q = buf.data();
  S* qd = q + n;
  S* qdd = qd + n;
  S* w = qdd + n;      // w[kl] = S_kl·q
  S* v = w + 9 * n;    // v[kl] = S_kl·qd
  S* res = v + 9 * n;  // elastic residual
  for (int i = 0; i < n; ++i) {
    q[i] = x(Var{q_.local + i});
    qd[i] = x(Var{qd_.local + i});
    qdd[i] = x.der(Var{qd_.local + i});
  }
  for (int k = 0; k < 9; ++k) {
    multiply_add(I.Skl[k], q, w + k * n);
    multiply_add(I.Skl[k], qd, v + k * n);
  }
  auto dot = [n](const auto& a, const S* b) {  // a row read in place: Sbar.row(k) is not copied
    S s(0.0);
    for (int i = 0; i < n; ++i) s += a(i) * b[i];
    return s;
  };
  auto dot2 = [n](const S* a, const S* b) {
    S s(0.0);
    for (int i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
  };

  // ---- frame_a's motion, in frame_a
  const Mat3<S> T_a = x.T(frame_a);
  const Vec3<S> om = x.w(frame_a), zz = x.z(frame_a);
  const Vec3<S> alpha = T_a * (x.a_0(frame_a) - g_);  // α = T_a·(a_0 − g)
  Vec3<S> St, Sqd, Sqdd;                              // ∫ρ·ū, ∫ρ·S·q̇, ∫ρ·S·q̈
  for (int k = 0; k < 3; ++k) {
    St(k) = I.U(k) + dot(I.Sbar.row(k), q);
    Sqd(k) = dot(I.Sbar.row(k), qd);
    Sqdd(k) = dot(I.Sbar.row(k), qdd);
  }
  Mat3<S> P, Dm, E;  // P_kl = ∫ρ·ū_k·ū_l, D_kl = ∫ρ·ū_k·u̇_l, E_kl = ∫ρ·ū_k·ü_l
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      P(k, l) = I.Ukl(k, l) + dot(I.US[3 * k + l], q) + dot(I.US[3 * l + k], q) +
                dot2(q, w + (3 * k + l) * n);
      Dm(k, l) = dot(I.US[3 * k + l], qd) + dot2(q, v + (3 * k + l) * n);
      E(k, l) = dot(I.US[3 * k + l], qdd) + dot2(qdd, w + (3 * l + k) * n);
    }
  const Mat3<S> J = Mat3<S>::Identity() * P.trace() - P;  // inertia about frame_a's origin
  Vec3<S> eps_E;                                          // ε_ijk·E_jk = ∫ρ·ū × ü
  eps_E << E(1, 2) - E(2, 1), E(2, 0) - E(0, 2), E(0, 1) - E(1, 0);

  // ---- frame_b: position, finite relative rotation, and their rates
  Vec3<S> u_t, ud_t, udd_t, th, thd, thdd;
  for (int k = 0; k < 3; ++k) {
    u_t(k) = q[D.u_b[k]];
    ud_t(k) = qd[D.u_b[k]];
    udd_t(k) = qdd[D.u_b[k]];
    th(k) = q[D.theta_b[k]];
    thd(k) = qd[D.theta_b[k]];
    thdd(k) = qdd[D.theta_b[k]];
  }
  const Vec3<S> p_b = D.p0_b.cast<S>() + u_t;
  // rotate by θ1 about x, then θ2 about the new y, then θ3 about the new z (three revolutes)
  Mat3<S> T_rel = Mat3<S>::Identity();
  Vec3<S> w_b = om, z_b = zz;
  for (int k = 0; k < 3; ++k) {
    const Vec3d e = Vec3d::Unit(k);
    const Mat3<S> P = planar_rotation<S>(e, th(k));
    const Vec3<S> w_in = P * w_b;
    z_b = P * z_b + e.cast<S>() * thdd(k) + w_in.cross(e.cast<S>()) * thd(k);
    w_b = w_in + e.cast<S>() * thd(k);
    T_rel = P * T_rel;
  }
  const Mat3<S> Rt_a = T_a.transpose();
  r.set(kin_b_.r_0, Vec3<S>(x.r_0(frame_b) - x.r_0(frame_a) - Rt_a * p_b));
  r.set(kin_b_.T, Mat3<S>(x.T(frame_b) - T_rel * T_a));
  r.set(kin_b_.v_0, Vec3<S>(x.v_0(frame_b) - x.v_0(frame_a) - Rt_a * (om.cross(p_b) + ud_t)));
  r.set(kin_b_.w, Vec3<S>(x.w(frame_b) - w_b));
  r.set(kin_b_.a_0,
        Vec3<S>(x.a_0(frame_b) - x.a_0(frame_a) -
                Rt_a * (zz.cross(p_b) + om.cross(om.cross(p_b)) + 2.0 * om.cross(ud_t) + udd_t)));
  r.set(kin_b_.z, Vec3<S>(x.z(frame_b) - z_b));

  // ---- balance of the whole body (rigid virtual motions), in frame_a
  const Vec3<S> f_b_a = T_rel.transpose() * x.f(frame_b);
  const Vec3<S> t_b_a = T_rel.transpose() * x.t(frame_b);
  const Vec3<S> inertia_force =
      I.m * alpha + zz.cross(St) + om.cross(om.cross(St)) + 2.0 * om.cross(Sqd) + Sqdd;
  // rotary inertia outside the point field: d/dt(Jr·ω + Gr·q̇) + ω × (Jr·ω + Gr·q̇)
  Vec3<S> Gqd, Gqdd;
  for (int k = 0; k < 3; ++k) {
    Gqd(k) = dot(I.Gr.row(k), qd);
    Gqdd(k) = dot(I.Gr.row(k), qdd);
  }
  const Vec3<S> h_r = I.Jr * om + Gqd;
  const Vec3<S> inertia_torque = St.cross(alpha) + J * zz + om.cross(Vec3<S>(J * om)) +
                                 2.0 * (om * Dm.trace() - Dm.transpose() * om) + eps_E + I.Jr * zz +
                                 Gqdd + om.cross(h_r);
  r.set(f_, Vec3<S>(x.f(frame_a) + f_b_a - inertia_force));
  r.set(t_, Vec3<S>(x.t(frame_a) + t_b_a + p_b.cross(f_b_a) - inertia_torque));

  // ---- elastic equations: ∫ρ·Sᵀ·ā + K·q + C·q̇ − Q_b = 0
  const Mat3<S> Mz = skew<S>(zz) + skew<S>(om) * skew<S>(om);  // z × ū + ω × (ω × ū) = M·ū
  const Mat3<S> Om = skew<S>(om);
  for (int i = 0; i < n; ++i) {
    S e = I.Sbar(0, i) * alpha(0) + I.Sbar(1, i) * alpha(1) + I.Sbar(2, i) * alpha(2) +
          I.Gr(0, i) * zz(0) + I.Gr(1, i) * zz(1) + I.Gr(2, i) * zz(2);  // + Grᵀ·ż
    for (int l = 0; l < 3; ++l)
      for (int m = 0; m < 3; ++m) {
        // ∫ρ·S_lᵀ·ū_m = ŪS_mlᵀ + S_lm·q
        e += Mz(l, m) * (I.US[3 * m + l](i) + w[(3 * l + m) * n + i]);
        e += 2.0 * Om(l, m) * v[(3 * l + m) * n + i];  // 2·∫ρ·S_lᵀ·(ω × S·q̇)_l
      }
    res[i] = e;
  }
  multiply_add(I.mff, qdd, res);
  multiply_add(I.K, q, res);
  // Geometric stiffening (DynBeam `stiffening`): + K_G·q, the virtual work of the axial force
  // N(x) = N_b − ρA·∫_x^L ā_x on the slopes, ā_x = α_x − (ω_y² + ω_z²)·x on the undeformed axis
  // (components/beam/invariants.hpp). N_b, α and ω are unknowns: the Jacobian gets their terms.
  if (D.KG[0].size() != 0) {
    const S load[3] = {f_b_a(0), alpha(0), om(1) * om(1) + om(2) * om(2)};
    for (int k = 0; k < 3; ++k) multiply_add_scaled(D.KG[k], load[k], q, res);
  }
  multiply_add(D.C, qd, res);
  // frame_b's load resolved in frame_a (thesis (42)): exact virtual work for the force; for the
  // torque exact to first order in θ, so that a load fixed in frame_a gives the linear statics
  for (int k = 0; k < 3; ++k) {
    res[D.u_b[k]] -= f_b_a(k);
    res[D.theta_b[k]] -= t_b_a(k);
  }
  for (int i = 0; i < n; ++i) {
    r(der_q_, i) = x.der(Var{q_.local + i}) - qd[i];  // der(q) = qd
    r(elastic_, i) = res[i];
  }
  r.set(out_u_, Vec3<S>(x(u_out_) - u_t));
  r.set(out_theta_, Vec3<S>(x(theta_out_) - th));
}

}  // namespace flexframe
