// flexframe/components/prismatic.hpp — a prismatic joint: frame_b slides along the axis n by s.
//
// Frames: frame_a, frame_b (same orientation). Axis n [-] resolved in frame_a, normalised.
// Kinematic relation frame_a -> frame_b through s: r_b = r_a + T_aᵀ·n·s.
// Variables: s [m], v [m/s], a [m/s²], f [N] (the axis force on frame_b's side).
// Equations: 24 kinematic, 6 flow (massless joint), 4 axis (joint_axis.hpp) — 34.
#pragma once

#include "flexframe/components/frame_equations.hpp"
#include "flexframe/components/joint_axis.hpp"

namespace flexframe {

class Prismatic : public ComponentBase<Prismatic> {
 public:
  struct Params {
    Vec3d n = Vec3d(1.0, 0.0, 0.0);  ///< direction of sliding in frame_a [-], nonzero
    AxisParams axis;                 ///< start position, spring, damper, drive, or prescribed s(t)
  };
  Prismatic(const std::string& name, const Params& p);
  explicit Prismatic(const std::string& name);
  const char* type() const override { return "Prismatic"; }
  CutPreference cut_preference() const override { return CutPreference::kJoint; }
  void breakpoints(std::vector<double>& out) const override { axis_breakpoints(p_.axis, out); }

  Frame frame_a{this, "frame_a"};
  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    const S s = x(k_.s), v = x(k_.v), a = x(k_.a);
    const Mat3<S> T_a = x.T(frame_a);
    const Vec3<S> w_a = x.w(frame_a), z_a = x.z(frame_a);
    const Vec3<S> n = n_.cast<S>();
    const Vec3<S> r_rel = n * s;  // frame_b origin from frame_a origin, in frame_a
    r.set(e_.r_0, Vec3<S>(x.r_0(frame_b) - x.r_0(frame_a) - T_a.transpose() * r_rel));
    r.set(e_.T, Mat3<S>(x.T(frame_b) - T_a));  // T_b = T_a
    // v_b = v_a + T_aᵀ·(w_a × n·s + n·ṡ)
    r.set(e_.v_0,
          Vec3<S>(x.v_0(frame_b) - x.v_0(frame_a) - T_a.transpose() * (w_a.cross(r_rel) + n * v)));
    r.set(e_.w, Vec3<S>(x.w(frame_b) - w_a));  // w_b = w_a
    // a_b = a_a + T_aᵀ·(z_a × n·s + w_a × (w_a × n·s) + 2·w_a × n·ṡ + n·s̈)
    r.set(e_.a_0, Vec3<S>(x.a_0(frame_b) - x.a_0(frame_a) -
                          T_a.transpose() * (z_a.cross(r_rel) + w_a.cross(w_a.cross(r_rel)) +
                                             2.0 * w_a.cross(n) * v + n * a)));
    r.set(e_.z, Vec3<S>(x.z(frame_b) - z_a));                                     // z_b = z_a
    r.set(f_, Vec3<S>(x.f(frame_a) + x.f(frame_b)));                              // f_a = −f_b
    r.set(t_, Vec3<S>(x.t(frame_a) + x.t(frame_b) + r_rel.cross(x.f(frame_b))));  // about a
    axis_equations(x, r, k_, p_.axis, S(-n.dot(x.f(frame_b))));                   // f = −n·f_b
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
