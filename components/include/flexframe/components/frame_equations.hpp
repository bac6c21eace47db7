// flexframe/components/frame_equations.hpp — equation blocks shared by components: the 24 kinematic
// equations that determine one frame's potentials, and the Newton–Euler equations of a rigid body.
#pragma once

#include <string>

#include "flexframe/core/component.hpp"

namespace flexframe {

/// 24 kinematic equations for one frame: r_0 (3), R.T (9), v_0 (3), w (3), a_0 (3), z (3).
struct FrameEqs {
  Eqs r_0, T, v_0, w, a_0, z;
};

/// Declares the 24 kinematic equations, named "<prefix>.r_0[1]" ...
FrameEqs declare_frame_equations(Declaration& d, const std::string& prefix);

/// Frame f held at rest at position r0_W [m] with orientation T_FW (world -> frame).
template <class S>
void frame_at_rest(const Eval<S>& x, Residual<S>& r, const FrameEqs& e, const Frame& f,
                   const Vec3d& r0_W, const Mat3d& T_FW) {
  r.set(e.r_0, Vec3<S>(x.r_0(f) - r0_W));  // r_0 = r0
  r.set(e.T, Mat3<S>(x.T(f) - T_FW));      // T = T0
  r.set(e.v_0, x.v_0(f));                  // v_0 = 0
  r.set(e.w, x.w(f));                      // w = 0
  r.set(e.a_0, x.a_0(f));                  // a_0 = 0
  r.set(e.z, x.z(f));                      // z = 0
}

/// frame_b rigidly offset from frame_a by r_AB (resolved in frame_a), same orientation:
///   r_b = r_a + T_aᵀ·r_AB, v_b = v_a + T_aᵀ·(w_a × r_AB),
///   a_b = a_a + T_aᵀ·(z_a × r_AB + w_a × (w_a × r_AB)), T_b = T_a, w_b = w_a, z_b = z_a.
template <class S>
void rigid_offset(const Eval<S>& x, Residual<S>& r, const FrameEqs& e, const Frame& a,
                  const Frame& b, const Vec3d& r_AB) {
  const Mat3<S> Rt = x.T(a).transpose();
  const Vec3<S> w = x.w(a), z = x.z(a);
  const Vec3<S> r_ab = r_AB.cast<S>();
  r.set(e.r_0, Vec3<S>(x.r_0(b) - x.r_0(a) - Rt * r_ab));
  r.set(e.T, Mat3<S>(x.T(b) - x.T(a)));
  r.set(e.v_0, Vec3<S>(x.v_0(b) - x.v_0(a) - Rt * w.cross(r_ab)));
  r.set(e.w, Vec3<S>(x.w(b) - w));
  r.set(e.a_0, Vec3<S>(x.a_0(b) - x.a_0(a) - Rt * (z.cross(r_ab) + w.cross(w.cross(r_ab)))));
  r.set(e.z, Vec3<S>(x.z(b) - z));
}

/// Mass properties of a rigid body, resolved in its frame_a.
struct MassProperties {
  double m = 1.0;                      ///< mass [kg], > 0
  Vec3d r_CM = Vec3d::Zero();          ///< centre of mass from frame_a origin, in frame_a [m]
  Mat3d I = Mat3d::Identity() * 1e-3;  ///< inertia about the centre of mass, in frame_a [kg·m²]
};

/// Checks m > 0 and I symmetric positive semi-definite with the triangle inequalities.
void check_mass_properties(const Component& c, const MassProperties& p);

/// Cut force and torque a rigid body needs at frame_a (resolved in frame_a), Modelica's Body:
///   f = m·(T·(a_0 − g) + z × r_CM + w × (w × r_CM))
///   t = I·z + w × (I·w) + r_CM × f
template <class S>
void newton_euler(const Eval<S>& x, const Frame& a, const MassProperties& p, const Vec3d& g_W,
                  Vec3<S>& f, Vec3<S>& t) {
  const Mat3<S> T = x.T(a);
  const Vec3<S> w = x.w(a), z = x.z(a);
  const Vec3<S> r_cm = p.r_CM.cast<S>();
  f = p.m * (T * (x.a_0(a) - g_W) + z.cross(r_cm) + w.cross(w.cross(r_cm)));
  t = p.I * z + w.cross(Vec3<S>(p.I * w)) + r_cm.cross(f);
}

/// Kinetic and gravitational energy of a rigid body on frame `a` [J]:
/// E_kin = ½·m·|v_CM|² + ½·wᵀ·I·w (w and I in frame_a, I about the CM), E_pot = −m·g·r_CM (world).
template <class S>
Vec2<S> rigid_energy(const Eval<S>& x, const Frame& a, const MassProperties& p, const Vec3d& g_W) {
  const Mat3<S> T = x.T(a);
  const Vec3<S> w = x.w(a), r_cm = p.r_CM.cast<S>();
  const Vec3<S> v_cm = x.v_0(a) + T.transpose() * w.cross(r_cm);  // world
  const Vec3<S> r_cm_W = x.r_0(a) + T.transpose() * r_cm;
  Vec2<S> e;
  e(0) = 0.5 * p.m * v_cm.squaredNorm() + 0.5 * w.dot(Vec3<S>(p.I * w));
  e(1) = -p.m * g_W.cast<S>().dot(r_cm_W);
  return e;
}

}  // namespace flexframe
