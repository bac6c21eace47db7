// flexframe/components/flexible_body.hpp — a general flexible body in the floating frame of
// reference (thesis §2–4), its inertia described by invariants
// (flexframe/components/beam/invariants.hpp), optionally a chain of equal segments inside one
// component.
//
// Frames: frame_a is the body's reference frame (tangent frame: the deformation is measured from
// it), frame_b sits at a body point p0_b whose translation and rotation are deformation dofs.
// Both may stay unconnected (a free end carries no load).
// Kinematic relations: edge frame_a -> frame_b through q; potential root at frame_a.
// Segments: with `segments` = n > 1 the body is n FFRF bodies of the same data in a chain, segment
// j's frame_b being segment j+1's frame_a (joint j, internal to the component). Each segment is
// linear in its own tangent frame, so a large rotation of the whole is a chain of small ones.
// Variables, n = 1: q[1..N], qd[1..N] (differential), u_b[1..3] and theta_b[1..3] (frame_b's
// displacement and small rotation relative to frame_a, resolved in frame_a — the thesis's "local"
// results). n > 1: per segment j = 1..n, segment[j].q, .qd, .u_b, .theta_b (as above, its frame_b
// relative to its frame_a); after each segment j < n, joint j's 30 variables laid out and named as
// a Frame's: joint[j].r_0[1..3], joint[j].R.T[1,1]..[3,3], .v_0, .w, .a_0, .z (potentials) and
// joint[j].f, joint[j].t (the cut force and torque on segment j+1 there, resolved in the joint;
// segment j feels their negative); then u_b[1..3] and theta_b[1..3] of the whole body: frame_b
// relative to frame_a, u_b = T_a·(r_0,b − r_0,a) − n·p0_b and theta_b the Cardan angles of
// T_b·T_aᵀ = P_z(θ3)·P_y(θ2)·P_x(θ1) (θ1, θ3 in (−π, π], |θ2| < π/2), which for n = 1 are the
// segment's own. As root also r_0, Q, v_0, w_a (flexframe/components/rigid_body.hpp).
// Equations per segment (2N + 36): 24 kinematic for its frame_b (frame_b or joint j), 6 for the
// balance of the segment (its frame_a's or joint j−1's flows), N for der(q) = qd, N elastic,
// 6 outputs; n > 1 adds 6 for the whole body's outputs, named "segment[j].elastic[i]" and so on:
// n·(2N + 36) (+ 6), for n·(2N + 6) + 30·(n − 1) (+ 6) internal unknowns plus frame_b's 24
// potentials and frame_a's 6 flows, as in a chain of n separate bodies; as root 31 more.
// Energy outputs (3 more variables and equations): E_kin, E_el = ½·qᵀ·K·q and E_pot (gravity)
// of the whole body [J], summed over its segments.
//
// The equations are the principle of virtual work with the point acceleration, in frame_a,
//   ā = α + z × ū + ω × (ω × ū) + 2·ω × S·q̇ + S·q̈,   α = T_a·(a_0,a − g),
// for δq (elastic: ∫ρ·Sᵀ·ā + K·q + C·q̇ (+ K_G·q, optional) = Q_b) and for rigid virtual
// motions of the whole body
// (f_a + T_relᵀ·f_b = ∫ρ·ā, t_a + T_relᵀ·t_b + p_b × T_relᵀ·f_b = ∫ρ·ū × ā). Frame_b's pose
// uses the finite relative rotation T_rel = P_z(θ3)·P_y(θ2)·P_x(θ1) of the tip rotations, and its
// flows enter the elastic equations resolved in frame_a with that same T_rel (thesis (42)):
// Q_u = T_relᵀ·f_b is the exact virtual work of the force. The torque enters through the same map
// that gives frame_b's angular velocity, ω_b = T_rel·ω + H(θ)·θ̇: Q_θ = H(θ)ᵀ·t_b, so the port's
// power t_b·ω_b is exactly what the body receives. The thesis's Q_θ = T_relᵀ·t_b, this to first
// order in θ, stays as an option (FlexibleData::exact_torque_port) for its test models.
// (Per segment, frame_a and frame_b meaning that segment's ends.)
//
// Validity: the displacement field is linear in q, so a segment bent uniformly through θ keeps
// its chord length where the arc's chord is l·sin(θ)/θ ≈ l·(1 − θ²/6): its tip is off by about
// l·θ²/6. check_solution() warns when a segment's |θ_b| exceeds kRotationLimit = 0.1 rad
// (a chord error of 1.7e-3·l) and names the `segments` that would bring it back below.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "flexframe/components/beam/invariants.hpp"
#include "flexframe/components/frame_equations.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/taylor.hpp"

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

/// A frame's potentials and flows as values: those of a Frame connector or of a joint between two
/// segments (30 internal variables laid out as FrameLayout).
template <class S>
struct FrameValues {
  Vec3<S> r_0;  ///< origin in world [m]
  Mat3<S> T;    ///< world -> frame
  Vec3<S> v_0;  ///< origin velocity in world [m/s]
  Vec3<S> w;    ///< angular velocity in the frame [rad/s]
  Vec3<S> a_0;  ///< origin acceleration in world [m/s²]
  Vec3<S> z;    ///< angular acceleration in the frame [rad/s²]
  Vec3<S> f;    ///< cut force on the segment, in the frame [N]
  Vec3<S> t;    ///< cut torque on the segment, in the frame [N·m]
};

/// The 30 values from local variable `first` on (a Frame's local(), or a joint's first).
template <class S>
FrameValues<S> frame_values(const Eval<S>& x, int first) {
  auto vec = [&](int field) { return Vec3<S>(x(Vars<3>{first + field})); };
  FrameValues<S> v;
  v.r_0 = vec(FrameLayout::r_0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v.T(i, j) = x(Var{first + FrameLayout::T + 3 * i + j});
  v.v_0 = vec(FrameLayout::v_0);
  v.w = vec(FrameLayout::w);
  v.a_0 = vec(FrameLayout::a_0);
  v.z = vec(FrameLayout::z);
  v.f = vec(FrameLayout::f);
  v.t = vec(FrameLayout::t);
  return v;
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
  /// How frame_b's torque enters the elastic equations: true (the default) as Q_θ = H(θ)ᵀ·t_b,
  /// the transpose of the map that gives frame_b's angular velocity (exact power); false as the
  /// thesis's (42), Q_θ = T_relᵀ·t_b, exact to first order in θ, which gives the linear static
  /// solution for a torque fixed in frame_a (what the thesis's Dymola and Abaqus tables show).
  bool exact_torque_port = true;
  /// The body has no inertia at all (m = 0, every mass invariant zero: a StiffBeam). At a node
  /// of loads only it then takes the massless form (FlexibleBody::massless_equations).
  bool massless = false;
  /// The body's nodes, for drawing it (FlexibleBody's derived outputs node[k].r_0, .u_0,
  /// .theta_0): their undeformed positions in frame_a, and `shape` (6·K × N), the map from q to
  /// each node k's displacement (rows 6k .. 6k + 2) and small rotation (6k + 3 .. 6k + 5), in
  /// frame_a. Empty: no nodes to show (an FE body from files).
  struct Nodes {
    std::vector<Vec3d> x0;
    SparseMatrixd shape;
  } nodes;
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

/// The ∫ρ-integrals over one segment that its balance and energy rows read. Each is linear or
/// quadratic in q, q̇, q̈, so its gradient has a closed form: the Jacobian of those dense rows goes
/// through them (FlexibleBody::dense_jacobian), and only the few rows' dependence on these 44
/// numbers and on the frames needs AD.
template <class S>
struct SegmentIntegrals {
  Vec3<S> St, Sqd, Sqdd;  ///< ∫ρ·ū, ∫ρ·S·q̇, ∫ρ·S·q̈
  Mat3<S> P, Dm, E;       ///< ∫ρ·ū_k·ū_l, ∫ρ·ū_k·u̇_l, ∫ρ·ū_k·ü_l
  Vec3<S> Gqd, Gqdd;      ///< Gr·q̇, Gr·q̈ (the rotary inertia outside the point field)
  S kin_ff, el;           ///< ½·q̇ᵀ·m_ff·q̇, ½·qᵀ·K·q
  /// The scalars in a fixed order: St, Sqd, Sqdd, P, Dm, E (row-major), Gqd, Gqdd, kin_ff, el.
  static constexpr int kSize = 44;
  template <class Fn>
  void visit(Fn&& fn) {
    for (Vec3<S>* v : {&St, &Sqd, &Sqdd})
      for (int k = 0; k < 3; ++k) fn((*v)(k));
    for (Mat3<S>* m : {&P, &Dm, &E})
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) fn((*m)(k, l));
    for (Vec3<S>* v : {&Gqd, &Gqdd})
      for (int k = 0; k < 3; ++k) fn((*v)(k));
    fn(kin_ff);
    fn(el);
  }
};

class FlexibleBody : public ComponentBase<FlexibleBody> {
 public:
  struct Params {
    std::shared_ptr<const FlexibleData> data;  ///< of one segment
    int segments = 1;                          ///< equal segments in a chain, >= 1
    /// initial deformation and rate, segment after segment, each in its own frame_a (n·N values;
    /// empty = zero)
    Eigen::VectorXd q_start, qd_start;
    RootStart start;  ///< initial rigid state, when the body is a root
  };
  /// Largest elastic rotation |θ_b| of one segment [rad] inside the linear validity (header).
  static constexpr double kRotationLimit = 0.1;
  FlexibleBody(const std::string& name, const Params& p);
  const char* type() const override { return "FlexibleBody"; }
  CutPreference cut_preference() const override { return CutPreference::kBody; }
  /// A body without inertia (FlexibleData::massless, one segment): where its frame's node holds
  /// only loads, it takes the massless form (massless_equations).
  bool massless() const override { return p_.data && p_.data->massless && p_.segments == 1; }
  /// In the massless form, which equations were differentiated and what they give.
  void describe(std::vector<std::string>& lines) const override;
  bool has_root_start() const override { return !p_.start.is_default(); }
  /// One segment's data.
  const FlexibleData& data() const { return *p_.data; }
  int segments() const { return p_.segments; }
  /// Warns when a segment's elastic rotation |θ_b| exceeds kRotationLimit.
  void check_solution(const Eval<double>& x, std::vector<std::string>& warnings) const override;
  /// With FlexibleData::nodes: each node k = 1..K's position node[k].r_0[1..3] [m], displacement
  /// node[k].u_0[1..3] [m] and small rotation node[k].theta_0[1..3] [rad] from its undeformed
  /// place in frame_a, all resolved in world (segment[j].node[k]… per segment when n > 1, each
  /// relative to its own frame_a).
  std::vector<std::string> derived_output_names() const override;
  void derived_outputs(const Eval<double>& x, double* out) const override;
  /// One segment's products at a time: kScratchPerDof·N scalars, kScratchDoublesPerDof·N doubles.
  ScratchSize scratch_size() const override;
  /// What a user does about a rotation too large for the linear beam: "" names `segments`
  /// (DynBeam); a component without that parameter (StiffBeam) says what to do instead.
  virtual std::string large_rotation_remedy(int needed) const;

  Frame frame_a{this, "frame_a", /*optional=*/true};
  Frame frame_b{this, "frame_b", /*optional=*/true};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const;

  /// Each segment's balance rows and the energy rows: they read every deformation coordinate.
  const std::vector<int>& dense_equations() const override { return dense_eqs_; }
  /// Those rows by the chain rule through the segment integrals: AD over the 44 integrals and
  /// the 42 frame and tip values they combine with, closed-form gradients of the integrals;
  /// O(nnz of the invariants) per segment.
  void dense_jacobian(const Eval<double>& x, double* dy, double* dyp) const override;

 protected:
  void declare(Declaration& d) override;
  /// declare() for the massless form.
  void declare_massless(Declaration& d, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0);
  Params p_;

 private:
  /// Scratch per deformation dof, for one segment at a time: the residual's q, q̇, q̈, S_kl·q,
  /// S_kl·q̇ and elastic residual (22 scalars); dense_jacobian's S_klᵀ·q, S_klᵀ·q̈, m_ff·q̇ and
  /// K·q (20 doubles besides).
  static constexpr std::size_t kScratchPerDof = 3 + 9 + 9 + 1, kScratchDoublesPerDof = 20;
  /// One segment's variables and equations.
  struct Segment {
    Vars<1> q, qd;  // first of N
    Vars<3> u_out, theta_out;
    FrameEqs kin_b;
    Eqs f, t, der_q, elastic, out_u, out_theta;
  };
  /// The equations of one segment between a and b (flows acting on this segment); adds the
  /// segment's kinetic, elastic and gravitational energy to `energy`.
  template <class S>
  void segment_equations(const Eval<S>& x, Residual<S>& r, const Segment& s,
                         const FrameValues<S>& a, const FrameValues<S>& b, Vec3<S>& energy) const;
  /// The integrals from q, q̇, q̈ and w_kl = S_kl·q, v_kl = S_kl·q̇ (9·N each).
  template <class S>
  SegmentIntegrals<S> integrals(const S* q, const S* qd, const S* qdd, const S* w,
                                const S* v) const;
  /// The balance residuals of a segment (f_res, t_res, in its frame_a) and its energy (added to
  /// `energy`), from its integrals, its frame_a values, the flows f_b, t_b on its frame_b
  /// (resolved there) and frame_b's displacement u_t and rotation th.
  template <class S>
  void balance(const SegmentIntegrals<S>& A, const FrameValues<S>& a, const Vec3<S>& f_b,
               const Vec3<S>& t_b, const Vec3<S>& u_t, const Vec3<S>& th, Vec3<S>& f_res,
               Vec3<S>& t_res, Vec3<S>& energy) const;
  /// u_b and theta_b of the whole body, from its frames (segments > 1).
  template <class S>
  void body_outputs(const Eval<S>& x, Residual<S>& r) const;
  /// Frame_b's 24 kinematic equations from frame_a and the tip's q, q̇, q̈; the finite relative
  /// rotation T_rel and the Cardan map H (ω_b = T_rel·ω + H·θ̇) for the elastic equations.
  template <class S>
  void tip_kinematics(Residual<S>& r, const FrameEqs& kin, const FrameValues<S>& a,
                      const FrameValues<S>& b, const S* q, const S* qd, const S* qdd,
                      Mat3<S>& T_rel, Mat3<S>& H) const;
  /// The massless body at a node of loads only (massless()): no inertia, so the balance and
  /// K·q + C·q̇ = Q_b hold at every instant, and their time derivatives, in the rates of the
  /// cut flows, give q̇ and q̈ (q̇ alone is given by C·q̇ = Q_b − K·q when C ≠ 0).
  template <class S>
  void massless_equations(const Eval<S>& x, Residual<S>& r) const;
  /// The variables and equations of the massless form (massless_equations), when on.
  struct Massless {
    bool on = false;
    Vars<1> qdd;                     // first of N: q̈ (q̇ is qd, algebraic unless damped)
    int rates_a = -1, rates_b = -1;  // first of each frame's 12 flow rates
    Eqs der_f, der_t, der2_f, der2_t, der_elastic, der2_elastic, der_q;
  };
  Massless massless_;
  Vec3d g_ = Vec3d::Zero();
  std::vector<Segment> segments_;
  std::vector<int> joints_;    // first local variable of joint j + 1 (after segment j + 1)
  Vars<3> u_out_, theta_out_;  // the whole body's, segments > 1
  Eqs out_u_, out_theta_;
  Vars<3> energy_vars_;  // E_kin, E_el, E_pot of the whole body
  Eqs energy_;
  std::vector<int> dense_eqs_;  // per segment balance.f, balance.t; then energy
  RootVars root_;
};

template <class S>
void FlexibleBody::equations(const Eval<S>& x, Residual<S>& r) const {
  if (massless_.on) return massless_equations(x, r);
  if (is_root()) root_equations(x, r, root_, frame_a);
  // segment j + 1 runs from joint j to joint j + 1; joint 0 is frame_a, joint n is frame_b
  const int last = p_.segments - 1;
  FrameValues<S> a = frame_values(x, frame_a.local());
  Vec3<S> energy = Vec3<S>::Zero();
  for (int j = 0; j < last; ++j) {
    const FrameValues<S> joint = frame_values(x, joints_[j]);
    FrameValues<S> b = joint;  // the joint's flows act on the next segment, their negative here
    b.f = -joint.f;
    b.t = -joint.t;
    segment_equations(x, r, segments_[j], a, b, energy);
    a = joint;
  }
  segment_equations(x, r, segments_[last], a, frame_values(x, frame_b.local()), energy);
  if (last > 0) body_outputs(x, r);
  r.set(energy_, Vec3<S>(x(energy_vars_) - energy));  // E_kin, E_el, E_pot: sums over segments
}

template <class S>
void FlexibleBody::body_outputs(const Eval<S>& x, Residual<S>& r) const {
  using std::atan2;
  using std::sqrt;
  const Mat3<S> T_a = x.T(frame_a);
  const Mat3<S> R = x.T(frame_b) * T_a.transpose();  // frame_a -> frame_b
  const Vec3d p0 = p_.segments * p_.data->p0_b;      // frame_b in frame_a, undeformed
  // u_b = T_a·(r_0,b − r_0,a) − p0
  r.set(out_u_, Vec3<S>(x(u_out_) - T_a * (x.r_0(frame_b) - x.r_0(frame_a)) + p0.cast<S>()));
  // R = P_z(θ3)·P_y(θ2)·P_x(θ1): R_31 = s2, R_32 = −c2·s1, R_33 = c2·c1, R_21 = −c2·s3,
  // R_11 = c2·c3 (|θ2| < π/2)
  const Vec3<S> th(atan2(-R(2, 1), R(2, 2)),
                   atan2(R(2, 0), sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2))),
                   atan2(-R(1, 0), R(0, 0)));
  r.set(out_theta_, Vec3<S>(x(theta_out_) - th));
}

template <class S>
void FlexibleBody::segment_equations(const Eval<S>& x, Residual<S>& r, const Segment& s,
                                     const FrameValues<S>& a, const FrameValues<S>& b,
                                     Vec3<S>& energy) const {
  const FlexibleData& D = *p_.data;
  const FlexibleInvariants& I = D.inv;
  const int n = I.n;

  // scratch (the Workspace's): q, qd, qdd, then S_kl·q (9), S_kl·qd (9), generalised forces
  const std::size_t size = kScratchPerDof * static_cast<std::size_t>(n);
  S* q = x.scratch(size);
  std::fill(q, q + size, S(0.0));
  S* qd = q + n;
  S* qdd = qd + n;
  S* w = qdd + n;      // w[kl] = S_kl·q
  S* v = w + 9 * n;    // v[kl] = S_kl·qd
  S* res = v + 9 * n;  // elastic residual
  for (int i = 0; i < n; ++i) {
    q[i] = x(Var{s.q.local + i});
    qd[i] = x(Var{s.qd.local + i});
    qdd[i] = x.der(Var{s.qd.local + i});
  }
  for (int k = 0; k < 9; ++k) {
    multiply_add(I.Skl[k], q, w + k * n);
    multiply_add(I.Skl[k], qd, v + k * n);
  }

  // ---- frame_a's motion, in frame_a
  const Mat3<S> T_a = a.T;
  const Vec3<S> om = a.w, zz = a.z;
  const Vec3<S> alpha = T_a * (a.a_0 - g_);  // α = T_a·(a_0 − g)

  // ---- frame_b: position, finite relative rotation, and their rates
  Vec3<S> u_t, th;
  for (int k = 0; k < 3; ++k) u_t(k) = q[D.u_b[k]], th(k) = q[D.theta_b[k]];
  Mat3<S> T_rel, H;
  tip_kinematics(r, s.kin_b, a, b, q, qd, qdd, T_rel, H);

  // ---- balance of the whole body (rigid virtual motions) and its energy. In the AD passes of
  // the Jacobian (S = Dual) these are dense rows, which dense_jacobian() gives: their values
  // there are never read, and the integrals would be a third of the pass
  if constexpr (!std::is_same_v<S, Dual>) {
    Vec3<S> f_res, t_res;
    balance(integrals(q, qd, qdd, w, v), a, b.f, b.t, u_t, th, f_res, t_res, energy);
    r.set(s.f, f_res);
    r.set(s.t, t_res);
  }
  const Vec3<S> f_b_a = T_rel.transpose() * b.f;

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
  // (flexframe/components/beam/invariants.hpp). N_b, α and ω are unknowns: the Jacobian gets their
  // terms.
  if (D.KG[0].size() != 0) {
    const S load[3] = {f_b_a(0), alpha(0), om(1) * om(1) + om(2) * om(2)};
    for (int k = 0; k < 3; ++k) multiply_add_scaled(D.KG[k], load[k], q, res);
  }
  multiply_add(D.C, qd, res);
  // frame_b's load as generalised forces, the transpose of the maps that give frame_b's velocity
  // from q̇ (so the port's power is exact): Q_u = T_relᵀ·f_b (thesis (42)), Q_θ = Hᵀ·t_b
  const Vec3<S> Q_theta =
      D.exact_torque_port ? Vec3<S>(H.transpose() * b.t) : Vec3<S>(T_rel.transpose() * b.t);
  for (int k = 0; k < 3; ++k) {
    res[D.u_b[k]] -= f_b_a(k);
    res[D.theta_b[k]] -= Q_theta(k);
  }
  for (int i = 0; i < n; ++i) {
    r(s.der_q, i) = x.der(Var{s.q.local + i}) - qd[i];  // der(q) = qd
    r(s.elastic, i) = res[i];
  }
  r.set(s.out_u, Vec3<S>(x(s.u_out) - u_t));
  r.set(s.out_theta, Vec3<S>(x(s.theta_out) - th));
}

template <class S>
void FlexibleBody::tip_kinematics(Residual<S>& r, const FrameEqs& kin, const FrameValues<S>& a,
                                  const FrameValues<S>& b, const S* q, const S* qd, const S* qdd,
                                  Mat3<S>& T_rel, Mat3<S>& H) const {
  const FlexibleData& D = *p_.data;
  const Mat3<S> T_a = a.T;
  const Vec3<S> om = a.w, zz = a.z;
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
  T_rel = Mat3<S>::Identity();
  Mat3<S> P_z = Mat3<S>::Identity();
  Vec3<S> w_b = om, z_b = zz;
  for (int k = 0; k < 3; ++k) {
    const Vec3d e = Vec3d::Unit(k);
    const Mat3<S> P = planar_rotation<S>(e, th(k));
    const Vec3<S> w_in = P * w_b;
    z_b = P * z_b + e.cast<S>() * thdd(k) + w_in.cross(e.cast<S>()) * thd(k);
    w_b = w_in + e.cast<S>() * thd(k);
    T_rel = P * T_rel;
    P_z = P;
  }
  // ω_b = T_rel·ω + H·θ̇ in frame_b, with the Cardan columns H = [P_z·P_y·e_x, P_z·e_y, e_z]
  H.col(0) = T_rel.col(0);  // P_z·P_y·P_x·e_x = P_z·P_y·e_x
  H.col(1) = P_z.col(1);
  H.col(2) = Vec3d::UnitZ().cast<S>();
  const Mat3<S> Rt_a = T_a.transpose();
  r.set(kin.r_0, Vec3<S>(b.r_0 - a.r_0 - Rt_a * p_b));
  r.set(kin.T, Mat3<S>(b.T - T_rel * T_a));
  r.set(kin.v_0, Vec3<S>(b.v_0 - a.v_0 - Rt_a * (om.cross(p_b) + ud_t)));
  r.set(kin.w, Vec3<S>(b.w - w_b));
  r.set(kin.a_0,
        Vec3<S>(b.a_0 - a.a_0 -
                Rt_a * (zz.cross(p_b) + om.cross(om.cross(p_b)) + 2.0 * om.cross(ud_t) + udd_t)));
  r.set(kin.z, Vec3<S>(b.z - z_b));
}

template <class S>
void FlexibleBody::massless_equations(const Eval<S>& x, Residual<S>& r) const {
  using T2 = Taylor2<S>;
  const FlexibleData& D = *p_.data;
  const int n = D.inv.n;
  const Segment& s = segments_[0];
  const FrameValues<S> a = frame_values(x, frame_a.local()), b = frame_values(x, frame_b.local());
  // scratch: q, q̇, q̈ (unknowns here), then K·q, K·q̇, K·q̈
  const std::size_t size = 6 * static_cast<std::size_t>(n);
  S* q = x.scratch(size);
  std::fill(q, q + size, S(0.0));
  S* qd = q + n;
  S* qdd = qd + n;
  S* kq = qdd + n;
  for (int i = 0; i < n; ++i) {
    q[i] = x(Var{s.q.local + i});
    qd[i] = x(Var{s.qd.local + i});
    qdd[i] = x(Var{massless_.qdd.local + i});
  }
  multiply_add(D.inv.K, q, kq);
  multiply_add(D.inv.K, qd, kq + n);
  multiply_add(D.inv.K, qdd, kq + 2 * n);
  Mat3<S> T_rel0, H0;
  tip_kinematics(r, s.kin_b, a, b, q, qd, qdd, T_rel0, H0);

  // the flows and the tip coordinates as Taylor polynomials in time: their rates are unknowns
  auto flow = [&](const FrameValues<S>& v, int rates, int k) {
    Vec3<T2> out;
    for (int i = 0; i < 3; ++i)
      out(i) = T2::from_rates(k == 0 ? v.f(i) : v.t(i), x(Var{rates + 3 * k + i}),
                              x(Var{rates + 6 + 3 * k + i}));
    return out;
  };
  const Vec3<T2> f_a = flow(a, massless_.rates_a, 0), t_a = flow(a, massless_.rates_a, 1);
  const Vec3<T2> f_b = flow(b, massless_.rates_b, 0), t_b = flow(b, massless_.rates_b, 1);
  Vec3<T2> u_t, th;
  for (int k = 0; k < 3; ++k) {
    u_t(k) = T2::from_rates(q[D.u_b[k]], qd[D.u_b[k]], qdd[D.u_b[k]]);
    th(k) = T2::from_rates(q[D.theta_b[k]], qd[D.theta_b[k]], qdd[D.theta_b[k]]);
  }
  Mat3<T2> T_rel = Mat3<T2>::Identity(), P_z = Mat3<T2>::Identity();
  for (int k = 0; k < 3; ++k) {
    P_z = planar_rotation<T2>(Vec3d::Unit(k), th(k));
    T_rel = P_z * T_rel;
  }
  Mat3<T2> H;
  H.col(0) = T_rel.col(0);
  H.col(1) = P_z.col(1);
  H.col(2) = Vec3d::UnitZ().cast<T2>();
  const Vec3<T2> f_b_a = T_rel.transpose() * f_b;
  const Vec3<T2> p_b = D.p0_b.cast<T2>() + u_t;
  // no inertia: f_a + T_relᵀ·f_b = 0, t_a + T_relᵀ·t_b + p_b × T_relᵀ·f_b = 0
  const Vec3<T2> f_res = f_a + f_b_a;
  const Vec3<T2> t_res = t_a + T_rel.transpose() * t_b + p_b.cross(f_b_a);
  const Vec3<T2> Q_theta =
      D.exact_torque_port ? Vec3<T2>(H.transpose() * t_b) : Vec3<T2>(T_rel.transpose() * t_b);
  const std::array<Eqs, 3> fe{s.f, massless_.der_f, massless_.der2_f};
  const std::array<Eqs, 3> te{s.t, massless_.der_t, massless_.der2_t};
  for (int order = 0; order <= 2; ++order)
    for (int k = 0; k < 3; ++k) {
      r(fe[order], k) = f_res(k).rate(order);
      r(te[order], k) = t_res(k).rate(order);
    }
  // K·q + C·q̇ = Q_b and its rates; damped, q is a state and the second rate is not needed
  const bool damped = massless_.der_q.count > 0;
  S el(0.0);  // ½·qᵀ·K·q, before K·q becomes the residual
  for (int i = 0; i < n; ++i) el += 0.5 * q[i] * kq[i];
  std::array<S*, 3> res{kq, kq + n, kq + 2 * n};  // K·q^(k) − Q_b^(k) (+ C·q^(k+1))
  for (int order = 0; order <= 2; ++order)
    for (int k = 0; k < 3; ++k) {
      res[order][D.u_b[k]] -= f_b_a(k).rate(order);
      res[order][D.theta_b[k]] -= Q_theta(k).rate(order);
    }
  if (damped) {
    multiply_add(D.C, qd, res[0]);
    multiply_add(D.C, qdd, res[1]);
  }
  const std::array<Eqs, 3> ee{s.elastic, massless_.der_elastic, massless_.der2_elastic};
  for (int order = 0; order <= (damped ? 1 : 2); ++order)
    for (int i = 0; i < n; ++i) r(ee[order], i) = res[order][i];
  if (damped)
    for (int i = 0; i < n; ++i) r(massless_.der_q, i) = x.der(Var{s.q.local + i}) - qd[i];
  Vec3<S> u0, th0;
  for (int k = 0; k < 3; ++k) u0(k) = q[D.u_b[k]], th0(k) = q[D.theta_b[k]];
  r.set(s.out_u, Vec3<S>(x(s.u_out) - u0));
  r.set(s.out_theta, Vec3<S>(x(s.theta_out) - th0));
  r.set(energy_, Vec3<S>(x(energy_vars_) - Vec3<S>(S(0.0), el, S(0.0))));
}

template <class S>
SegmentIntegrals<S> FlexibleBody::integrals(const S* q, const S* qd, const S* qdd, const S* w,
                                            const S* v) const {
  const FlexibleInvariants& I = p_.data->inv;
  const int n = I.n;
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
  SegmentIntegrals<S> A;
  for (int k = 0; k < 3; ++k) {
    A.St(k) = I.U(k) + dot(I.Sbar.row(k), q);
    A.Sqd(k) = dot(I.Sbar.row(k), qd);
    A.Sqdd(k) = dot(I.Sbar.row(k), qdd);
    A.Gqd(k) = dot(I.Gr.row(k), qd);
    A.Gqdd(k) = dot(I.Gr.row(k), qdd);
  }
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      A.P(k, l) = I.Ukl(k, l) + dot(I.US[3 * k + l], q) + dot(I.US[3 * l + k], q) +
                  dot2(q, w + (3 * k + l) * n);
      A.Dm(k, l) = dot(I.US[3 * k + l], qd) + dot2(q, v + (3 * k + l) * n);
      A.E(k, l) = dot(I.US[3 * k + l], qdd) + dot2(qdd, w + (3 * l + k) * n);
    }
  A.kin_ff = S(0.0);
  A.el = S(0.0);
  for (int c = 0; c < I.mff.outerSize(); ++c)
    for (SparseMatrixd::InnerIterator it(I.mff, c); it; ++it)
      A.kin_ff += 0.5 * it.value() * qd[it.row()] * qd[c];
  for (int c = 0; c < I.K.outerSize(); ++c)
    for (SparseMatrixd::InnerIterator it(I.K, c); it; ++it)
      A.el += 0.5 * it.value() * q[it.row()] * q[c];
  return A;
}

template <class S>
void FlexibleBody::balance(const SegmentIntegrals<S>& A, const FrameValues<S>& a,
                           const Vec3<S>& f_b, const Vec3<S>& t_b, const Vec3<S>& u_t,
                           const Vec3<S>& th, Vec3<S>& f_res, Vec3<S>& t_res,
                           Vec3<S>& energy) const {
  const FlexibleData& D = *p_.data;
  const FlexibleInvariants& I = D.inv;
  const Mat3<S> T_a = a.T;
  const Vec3<S> om = a.w, zz = a.z;
  const Vec3<S> alpha = T_a * (a.a_0 - g_);  // α = T_a·(a_0 − g)
  Mat3<S> T_rel = Mat3<S>::Identity();       // P_z(θ3)·P_y(θ2)·P_x(θ1)
  for (int k = 0; k < 3; ++k) T_rel = planar_rotation<S>(Vec3d::Unit(k), th(k)) * T_rel;
  const Vec3<S> p_b = D.p0_b.cast<S>() + u_t;

  // rigid virtual motions, in frame_a: f_a + T_relᵀ·f_b = ∫ρ·ā, t_a + … = ∫ρ·ū × ā
  const Mat3<S> J = Mat3<S>::Identity() * A.P.trace() - A.P;  // inertia about frame_a's origin
  Vec3<S> eps_E;                                              // ε_ijk·E_jk = ∫ρ·ū × ü
  eps_E << A.E(1, 2) - A.E(2, 1), A.E(2, 0) - A.E(0, 2), A.E(0, 1) - A.E(1, 0);
  const Vec3<S> f_b_a = T_rel.transpose() * f_b;
  const Vec3<S> t_b_a = T_rel.transpose() * t_b;
  const Vec3<S> inertia_force =
      I.m * alpha + zz.cross(A.St) + om.cross(om.cross(A.St)) + 2.0 * om.cross(A.Sqd) + A.Sqdd;
  // rotary inertia outside the point field: d/dt(Jr·ω + Gr·q̇) + ω × (Jr·ω + Gr·q̇)
  const Vec3<S> h_r = I.Jr * om + A.Gqd;
  const Vec3<S> inertia_torque = A.St.cross(alpha) + J * zz + om.cross(Vec3<S>(J * om)) +
                                 2.0 * (om * A.Dm.trace() - A.Dm.transpose() * om) + eps_E +
                                 I.Jr * zz + A.Gqdd + om.cross(h_r);
  f_res = a.f + f_b_a - inertia_force;
  t_res = a.t + t_b_a + p_b.cross(f_b_a) - inertia_torque;

  // energy, in frame_a: a point moves with v_a + ω × ū + S·q̇, v_a = T_a·v_0,a, so
  // E_kin = ½m|v_a|² + v_a·(ω × ∫ρū + ∫ρS·q̇) + ½ωᵀJω + ω·∫ρ ū × u̇ + ½q̇ᵀm_ff q̇ + ½ωᵀJrω + ωᵀGr·q̇,
  // E_el = ½qᵀKq, E_pot = −g·(m·r_a + T_aᵀ·∫ρū)
  const Vec3<S> v_a = T_a * a.v_0;
  Vec3<S> eps_D;  // ∫ρ·ū × u̇
  eps_D << A.Dm(1, 2) - A.Dm(2, 1), A.Dm(2, 0) - A.Dm(0, 2), A.Dm(0, 1) - A.Dm(1, 0);
  energy(0) += 0.5 * I.m * v_a.squaredNorm() + v_a.dot(Vec3<S>(om.cross(A.St) + A.Sqd)) +
               0.5 * om.dot(Vec3<S>(J * om)) + om.dot(eps_D) + 0.5 * om.dot(Vec3<S>(I.Jr * om)) +
               om.dot(A.Gqd) + A.kin_ff;
  energy(1) += A.el;
  energy(2) -= g_.cast<S>().dot(Vec3<S>(I.m * a.r_0 + T_a.transpose() * A.St));
}

}  // namespace flexframe
