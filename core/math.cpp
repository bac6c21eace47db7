#include "flexframe/core/math.hpp"

namespace flexframe {

Vec4<double> T_to_quaternion(const Mat3d& T) {
  // Eigen's quaternion is the rotation R_WF = Tᵀ; Q = (x, y, z, w) in Modelica's order.
  const Eigen::Quaterniond q(Mat3d(T.transpose()));
  return {q.x(), q.y(), q.z(), q.w()};
}

Mat3d axis_rotation(const Vec3d& axis, double angle) {
  return planar_rotation<double>(axis.normalized(), angle);
}

}  // namespace flexframe
