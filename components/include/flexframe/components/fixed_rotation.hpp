// flexframe/components/fixed_rotation.hpp — frame_b rigidly translated by r and rotated by a
// fixed angle about an axis n relative to frame_a, massless (Modelica's Parts.FixedRotation with
// rotationType = RotationAxis).
//
// Frames: frame_a, frame_b. Kinematic relation frame_a -> frame_b. With R_rel the rotation
// matrix from frame_a to frame_b (a vector resolved in frame_a is R_rel·v in frame_b; R_rel =
// cos φ·I + (1 − cos φ)·n·nᵀ − sin φ·ñ for the angle φ about the unit axis n):
//   r_0b = r_0a + T_aᵀ·r                 T_b = R_rel·T_a
//   v_0b = v_0a + T_aᵀ·(w_a × r)         w_b = R_rel·w_a
//   a_0b = a_0a + T_aᵀ·(z_a × r + w_a × (w_a × r))     z_b = R_rel·z_a
// Flows (massless; frame_b's cut force and torque resolved in frame_a are R_relᵀ·f_b, R_relᵀ·t_b):
//   f_a + R_relᵀ·f_b = 0       t_a + R_relᵀ·t_b + r × (R_relᵀ·f_b) = 0
// Equations: 24 kinematic, 6 flow — 30.
#pragma once

#include "flexframe/components/frame_equations.hpp"

namespace flexframe {

class FixedRotation : public ComponentBase<FixedRotation> {
 public:
  struct Params {
    Vec3d r = Vec3d::Zero();         ///< frame_b origin from frame_a origin, in frame_a [m]
    Vec3d n = Vec3d(0.0, 0.0, 1.0);  ///< rotation axis, in frame_a (normalised; |n| > 1e-12) [1]
    double angle = 0.0;              ///< rotation angle about n, frame_a to frame_b [rad]
  };
  FixedRotation(const std::string& name, const Params& p);
  explicit FixedRotation(const std::string& name);  ///< no offset, no rotation
  const char* type() const override { return "FixedRotation"; }

  /// R_rel: a vector resolved in frame_a is R_rel·v resolved in frame_b.
  const Mat3d& R_rel() const { return R_rel_; }

  Frame frame_a{this, "frame_a"};
  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    const Mat3<S> R = R_rel_.cast<S>();
    const Mat3<S> Rt_a = x.T(frame_a).transpose();
    const Vec3<S> w = x.w(frame_a), z = x.z(frame_a);
    const Vec3<S> r_ab = p_.r.cast<S>();
    // r_0b = r_0a + T_aᵀ·r;  T_b = R_rel·T_a
    r.set(e_.r_0, Vec3<S>(x.r_0(frame_b) - x.r_0(frame_a) - Rt_a * r_ab));
    r.set(e_.T, Mat3<S>(x.T(frame_b) - R * x.T(frame_a)));
    // v_0b = v_0a + T_aᵀ·(w_a × r);  w_b = R_rel·w_a
    r.set(e_.v_0, Vec3<S>(x.v_0(frame_b) - x.v_0(frame_a) - Rt_a * w.cross(r_ab)));
    r.set(e_.w, Vec3<S>(x.w(frame_b) - R * w));
    // a_0b = a_0a + T_aᵀ·(z_a × r + w_a × (w_a × r));  z_b = R_rel·z_a
    r.set(e_.a_0, Vec3<S>(x.a_0(frame_b) - x.a_0(frame_a) -
                          Rt_a * (z.cross(r_ab) + w.cross(w.cross(r_ab)))));
    r.set(e_.z, Vec3<S>(x.z(frame_b) - R * z));
    // massless, with frame_b's flows resolved in frame_a (R_relᵀ·f_b):
    // f_a + R_relᵀ·f_b = 0;  t_a + R_relᵀ·t_b + r × (R_relᵀ·f_b) = 0
    const Vec3<S> f_b = R.transpose() * x.f(frame_b);
    r.set(f_, Vec3<S>(x.f(frame_a) + f_b));
    r.set(t_, Vec3<S>(x.t(frame_a) + R.transpose() * x.t(frame_b) + r_ab.cross(f_b)));
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  Mat3d R_rel_;
  FrameEqs e_;
  Eqs f_, t_;
};

}  // namespace flexframe
