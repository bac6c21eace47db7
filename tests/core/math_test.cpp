// Rotations: conventions (T maps world into frame), quaternions and their kinematics.
#include "flexframe/core/math.hpp"

#include <gtest/gtest.h>

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Rotation, PlanarRotationResolvesWorldVectorsInTheTurnedFrame) {
  // frame turned +90° about z: the world x axis points along the frame's −y axis
  const Mat3d T = planar_rotation<double>(Vec3d(0, 0, 1), kPi / 2);
  const Vec3d x_in_frame = T * Vec3d(1, 0, 0);
  EXPECT_NEAR(x_in_frame(0), 0.0, 1e-15);
  EXPECT_NEAR(x_in_frame(1), -1.0, 1e-15);
  EXPECT_NEAR((T * T.transpose() - Mat3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(T.determinant(), 1.0, 1e-15);
}

TEST(Rotation, QuaternionRoundTripAndAgreementWithAxisRotation) {
  const Vec3d axis = Vec3d(1, -2, 0.5).normalized();
  const Mat3d T = axis_rotation(axis, 2.1);
  const Vec4<double> q = T_to_quaternion(T);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_NEAR((quaternion_to_T<double>(q) - T).norm(), 0.0, 1e-14);
  // the vector part of the quaternion of a rotation by φ about n is n·sin(φ/2)
  EXPECT_NEAR((q.head<3>().cwiseAbs() - axis.cwiseAbs() * std::sin(1.05)).norm(), 0.0, 1e-14);
  // a scaled quaternion gives the same rotation (T normalises)
  EXPECT_NEAR((quaternion_to_T<double>(Vec4<double>(3.0 * q)) - T).norm(), 0.0, 1e-14);
}

TEST(Rotation, QuaternionRateGivesTheAngularVelocityInTheFrame) {
  // Ṫ = −skew(w)·T for w resolved in the frame; check Q̇ = ½Q⊗w by central differences
  const Vec4<double> q = T_to_quaternion(axis_rotation(Vec3d(0.3, 1, -0.2), 0.8));
  const Vec3d w(0.4, -1.1, 2.0);
  const double h = 1e-6;
  const Vec4<double> qd = quaternion_rate<double>(q, w);
  const Mat3d Td = (quaternion_to_T<double>(Vec4<double>(q + h * qd)) -
                    quaternion_to_T<double>(Vec4<double>(q - h * qd))) /
                   (2 * h);
  const Mat3d T = quaternion_to_T<double>(q);
  EXPECT_NEAR((Td + skew<double>(w) * T).norm(), 0.0, 1e-9);
  EXPECT_NEAR(q.dot(qd), 0.0, 1e-15);  // the rate keeps |Q| = 1
}

TEST(Rotation, SkewAndUnskew) {
  const Vec3d a(1, 2, 3), b(-4, 0.5, 2);
  EXPECT_NEAR((skew<double>(a) * b - a.cross(b)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((unskew<double>(skew<double>(a)) - a).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace flexframe
