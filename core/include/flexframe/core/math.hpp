// flexframe/core/math.hpp — small dense helpers on Eigen, templated on the scalar type.
//
// Orientation convention (Modelica MultiBody): a frame's orientation is stored as the matrix T
// that maps world-resolved vectors into the frame, v_F = T·v_W (Modelica's R.T). Its transpose
// maps frame vectors to world. Angular velocity w and angular acceleration z are resolved in the
// frame; z = der(w).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "flexframe/core/jet.hpp"

namespace flexframe {

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vec4 = Eigen::Matrix<S, 4, 1>;
template <class S>
using Vec2 = Eigen::Matrix<S, 2, 1>;

using Vec3d = Vec3<double>;
using Mat3d = Mat3<double>;

/// skew(a)·b = a × b
template <class S>
Mat3<S> skew(const Vec3<S>& a) {
  Mat3<S> m;
  m << S(0.0), -a(2), a(1), a(2), S(0.0), -a(0), -a(1), a(0), S(0.0);
  return m;
}

/// Transform from frame a into frame b when b is a rotated by `angle` about the unit axis n
/// (n has the same coordinates in a and b): T_ba = n·nᵀ + (I − n·nᵀ)·cos φ − skew(n)·sin φ.
template <class S>
Mat3<S> planar_rotation(const Vec3d& n, const S& angle) {
  using std::cos;
  using std::sin;
  const Mat3d nn = n * n.transpose();
  const Mat3d rest = Mat3d::Identity() - nn;
  const Mat3d sk = skew<double>(n);
  const S c = cos(angle);
  const S s = sin(angle);
  Mat3<S> t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t(i, j) = nn(i, j) + rest(i, j) * c - sk(i, j) * s;
  return t;
}

/// T (world -> frame) of the unit quaternion Q = (e1, e2, e3, s), vector part first as in
/// Modelica's Quaternion; Q is normalised here, so a slowly drifting norm does no harm.
/// R_WF = (s² − e·e)·I + 2·e·eᵀ + 2·s·skew(e), T = R_WFᵀ.
template <class S>
Mat3<S> quaternion_to_T(const Vec4<S>& q_raw) {
  using std::sqrt;
  const S norm = sqrt(q_raw.squaredNorm());
  const Vec4<S> q = q_raw / norm;
  const Vec3<S> e = q.template head<3>();
  const S s = q(3);
  return (Mat3<S>::Identity() * (s * s - e.squaredNorm()) + 2.0 * e * e.transpose() -
          2.0 * s * skew<S>(e));
}

/// dQ/dt for angular velocity w resolved in the rotating frame:
/// ė = ½(s·w + e × w), ṡ = −½ e·w  (Q̇ = ½ Q ⊗ (w, 0)).
template <class S>
Vec4<S> quaternion_rate(const Vec4<S>& q, const Vec3<S>& w) {
  const Vec3<S> e = q.template head<3>();
  Vec4<S> d;
  d.template head<3>() = 0.5 * (q(3) * w + e.cross(w));
  d(3) = -0.5 * e.dot(w);
  return d;
}

/// Unit quaternion (e, s) of the rotation T (world -> frame); used for initial values only.
Vec4<double> T_to_quaternion(const Mat3d& T);

/// T (world -> frame) for a frame rotated by `angle` [rad] about the world axis `axis`.
Mat3d axis_rotation(const Vec3d& axis, double angle);

/// vec(skew(w)) = w; the inverse of skew for a skew-symmetric argument.
template <class S>
Vec3<S> unskew(const Mat3<S>& m) {
  return Vec3<S>(0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1)));
}

}  // namespace flexframe
