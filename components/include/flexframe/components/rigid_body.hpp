// flexframe/components/rigid_body.hpp — RigidBody (frame_a) and BodyShape (frame_a, frame_b =
// frame_a offset by r_AB), Modelica's Body and BodyShape.
//
// Kinematic relations: potential root at frame_a (BodyShape also: edge frame_a -> frame_b).
// When the assembler makes the body a root — its tree has no World or Fixed — it owns the rigid
// states r_0[3] [m], Q[4] (unit quaternion, vector part first), v_0[3] [m/s], w_a[3] [rad/s,
// resolved in frame_a] and contributes 24 kinematic equations for frame_a plus 7 state equations.
// Equations: RigidBody 6 (Newton–Euler) + 2, as root 39; BodyShape 24 + 6 + 2, as root 63. The 2
// are the outputs E_kin = ½·m·|v_CM|² + ½·wᵀ·I·w and E_pot = −m·g·r_CM [J].
// Sign convention: frame flows act on the body: frame_a.f = m·(a_CM − g) minus what frame_b takes.
#pragma once

#include "flexframe/components/frame_equations.hpp"

namespace flexframe {

/// Initial rigid state, used only when the body becomes a root.
struct RootStart {
  Vec3d r_0 = Vec3d::Zero();    ///< frame_a position in world [m]
  Mat3d T = Mat3d::Identity();  ///< frame_a orientation (world -> frame_a)
  Vec3d v_0 = Vec3d::Zero();    ///< frame_a origin velocity in world [m/s]
  Vec3d w_a = Vec3d::Zero();    ///< angular velocity resolved in frame_a [rad/s]
  bool is_default() const {
    return r_0.isZero(0.0) && T.isIdentity(0.0) && v_0.isZero(0.0) && w_a.isZero(0.0);
  }
};

/// Rigid-body states and the equations that tie frame_a to them.
struct RootVars {
  Vars<3> r, v, w;
  Vars<4> Q;
  FrameEqs kin;
  Eqs der_r, der_Q;
};

RootVars declare_root(Declaration& d, const Component& c, const RootStart& start);

template <class S>
void root_equations(const Eval<S>& x, Residual<S>& r, const RootVars& k, const Frame& a) {
  const Vec4<S> Q = x(k.Q);
  r.set(k.kin.r_0, Vec3<S>(x.r_0(a) - x(k.r)));          // frame_a.r_0 = r_0
  r.set(k.kin.T, Mat3<S>(x.T(a) - quaternion_to_T(Q)));  // frame_a.T = T(Q)
  r.set(k.kin.v_0, Vec3<S>(x.v_0(a) - x(k.v)));          // frame_a.v_0 = v_0
  r.set(k.kin.w, Vec3<S>(x.w(a) - x(k.w)));              // frame_a.w = w_a
  r.set(k.kin.a_0, Vec3<S>(x.a_0(a) - x.der(k.v)));      // frame_a.a_0 = der(v_0)
  r.set(k.kin.z, Vec3<S>(x.z(a) - x.der(k.w)));          // frame_a.z = der(w_a)
  r.set(k.der_r, Vec3<S>(x.der(k.r) - x(k.v)));          // der(r_0) = v_0
  r.set(k.der_Q, Vec4<S>(x.der(k.Q) - quaternion_rate(Q, Vec3<S>(x(k.w)))));  // Q̇ = ½Q⊗w
}

class RigidBody : public ComponentBase<RigidBody> {
 public:
  struct Params {
    MassProperties mass;
    RootStart start;  ///< initial state if the body moves freely
  };
  RigidBody(const std::string& name, const Params& p);
  explicit RigidBody(const std::string& name);
  const char* type() const override { return "RigidBody"; }
  bool has_root_start() const override { return !p_.start.is_default(); }
  /// cm.r_0[1..3]: the centre of mass in world [m], and m [kg] (for `flexframe view`): derived
  /// outputs, computed where results are written.
  std::vector<std::string> derived_output_names() const override {
    return {"cm.r_0[1]", "cm.r_0[2]", "cm.r_0[3]", "m"};
  }
  void derived_outputs(const Eval<double>& x, double* out) const override {
    const Vec3d cm = x.r_0(frame_a) + x.T(frame_a).transpose() * p_.mass.r_CM;
    for (int i = 0; i < 3; ++i) out[i] = cm(i);
    out[3] = p_.mass.m;
  }

  Frame frame_a{this, "frame_a", /*optional=*/true};  // a free body may stand alone

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    if (is_root()) root_equations(x, r, root_, frame_a);
    Vec3<S> f, t;
    newton_euler(x, frame_a, p_.mass, g_, f, t);
    r.set(f_, Vec3<S>(x.f(frame_a) - f));  // frame_a.f = m·(a_CM − g) in frame_a
    r.set(t_, Vec3<S>(x.t(frame_a) - t));  // frame_a.t = I·z + w × I·w + r_CM × f
    r.set(energy_, Vec2<S>(x(energy_vars_) - rigid_energy(x, frame_a, p_.mass, g_)));
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  Vec3d g_ = Vec3d::Zero();
  RootVars root_;
  Eqs f_, t_, energy_;
  Vars<2> energy_vars_;  // E_kin, E_pot
};

class BodyShape : public ComponentBase<BodyShape> {
 public:
  struct Params {
    Vec3d r_AB = Vec3d(1.0, 0.0, 0.0);  ///< frame_b origin from frame_a origin, in frame_a [m]
    MassProperties mass;                ///< r_CM and I relative to frame_a
    RootStart start;
  };
  BodyShape(const std::string& name, const Params& p);
  explicit BodyShape(const std::string& name);
  const char* type() const override { return "BodyShape"; }
  /// cm.r_0[1..3] and m, as RigidBody's (for `flexframe view`).
  std::vector<std::string> derived_output_names() const override {
    return {"cm.r_0[1]", "cm.r_0[2]", "cm.r_0[3]", "m"};
  }
  void derived_outputs(const Eval<double>& x, double* out) const override {
    const Vec3d cm = x.r_0(frame_a) + x.T(frame_a).transpose() * p_.mass.r_CM;
    for (int i = 0; i < 3; ++i) out[i] = cm(i);
    out[3] = p_.mass.m;
  }
  bool has_root_start() const override { return !p_.start.is_default(); }

  Frame frame_a{this, "frame_a", /*optional=*/true};
  Frame frame_b{this, "frame_b", /*optional=*/true};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    if (is_root()) root_equations(x, r, root_, frame_a);
    rigid_offset(x, r, kin_b_, frame_a, frame_b, p_.r_AB);
    Vec3<S> f, t;
    newton_euler(x, frame_a, p_.mass, g_, f, t);
    const Vec3<S> f_b = x.f(frame_b);            // same orientation as frame_a
    r.set(f_, Vec3<S>(x.f(frame_a) + f_b - f));  // f_a + f_b = m·(a_CM − g)
    r.set(t_, Vec3<S>(x.t(frame_a) + x.t(frame_b) + p_.r_AB.cast<S>().cross(f_b) - t));
    r.set(energy_, Vec2<S>(x(energy_vars_) - rigid_energy(x, frame_a, p_.mass, g_)));
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  Vec3d g_ = Vec3d::Zero();
  RootVars root_;
  FrameEqs kin_b_;
  Eqs f_, t_, energy_;
  Vars<2> energy_vars_;  // E_kin, E_pot
};

}  // namespace flexframe
