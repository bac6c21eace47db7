// flexframe/components/revolute.hpp — a revolute joint: frame_b turns about the axis n by the angle
// phi.
//
// Frames: frame_a, frame_b (same origin). Axis n [-] is resolved in frame_a (and, being the axis
// of rotation, has the same coordinates in frame_b); it is normalised. Kinematic relation
// frame_a -> frame_b through phi, with T_rel = planar_rotation(n, phi) mapping frame_a into
// frame_b. Variables: phi [rad], w [rad/s], a [rad/s²], tau [N·m] (the axis torque on frame_b's
// side). Equations: 24 kinematic, 6 flow (massless joint), 4 axis (joint_axis.hpp) — 34.
#pragma once

#include "flexframe/components/frame_equations.hpp"
#include "flexframe/components/joint_axis.hpp"

namespace flexframe {

class Revolute : public ComponentBase<Revolute> {
 public:
  struct Params {
    Vec3d n = Vec3d(0.0, 0.0, 1.0);  ///< axis of rotation in frame_a [-], nonzero
    AxisParams axis;                 ///< start angle, spring, damper, drive, or prescribed phi(t)
  };
  Revolute(const std::string& name, const Params& p);
  explicit Revolute(const std::string& name);
  const char* type() const override { return "Revolute"; }
  CutPreference cut_preference() const override { return CutPreference::kJoint; }
  void breakpoints(std::vector<double>& out) const override { axis_breakpoints(p_.axis, out); }

  Frame frame_a{this, "frame_a"};
  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    const S phi = x(k_.s), w = x(k_.v), a = x(k_.a);
    const Mat3<S> T_rel = planar_rotation<S>(n_, phi);
    const Vec3<S> n = n_.cast<S>();
    const Vec3<S> w_a_in_b = T_rel * x.w(frame_a);
    r.set(e_.r_0, Vec3<S>(x.r_0(frame_b) - x.r_0(frame_a)));           // r_b = r_a
    r.set(e_.T, Mat3<S>(x.T(frame_b) - T_rel * x.T(frame_a)));         // T_b = T_rel·T_a
    r.set(e_.v_0, Vec3<S>(x.v_0(frame_b) - x.v_0(frame_a)));           // v_b = v_a
    r.set(e_.w, Vec3<S>(x.w(frame_b) - w_a_in_b - n * w));             // w_b = T_rel·w_a + n·ϕ̇
    r.set(e_.a_0, Vec3<S>(x.a_0(frame_b) - x.a_0(frame_a)));           // a_b = a_a
    r.set(e_.z, Vec3<S>(x.z(frame_b) - T_rel * x.z(frame_a) - n * a -  // z_b = T_rel·z_a + n·ϕ̈
                        w_a_in_b.cross(n) * w));  //   + (T_rel·w_a) × n·ϕ̇
    r.set(f_, Vec3<S>(x.f(frame_a) + T_rel.transpose() * x.f(frame_b)));  // f_a = −T_relᵀ·f_b
    r.set(t_, Vec3<S>(x.t(frame_a) + T_rel.transpose() * x.t(frame_b)));  // t_a = −T_relᵀ·t_b
    axis_equations(x, r, k_, p_.axis, S(-n.dot(x.t(frame_b))));           // tau = −n·t_b
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  Vec3d n_;
  FrameEqs e_;
  Eqs f_, t_;
  AxisVars k_;
};

}  // namespace flexframe
