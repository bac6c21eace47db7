#include "flexframe/components/frame_equations.hpp"

#include <Eigen/Eigenvalues>

namespace flexframe {

FrameEqs declare_frame_equations(Declaration& d, const std::string& prefix) {
  FrameEqs e;
  e.r_0 = d.equations(prefix + ".r_0", 3, EqKind::kKinematic, EqLevel::kPosition);
  e.T = d.equations(prefix + ".R.T", 9, EqKind::kKinematic, EqLevel::kPosition);
  e.v_0 = d.equations(prefix + ".v_0", 3, EqKind::kKinematic, EqLevel::kVelocity);
  e.w = d.equations(prefix + ".w", 3, EqKind::kKinematic, EqLevel::kVelocity);
  e.a_0 = d.equations(prefix + ".a_0", 3, EqKind::kKinematic, EqLevel::kAcceleration);
  e.z = d.equations(prefix + ".z", 3, EqKind::kKinematic, EqLevel::kAcceleration);
  return e;
}

void check_mass_properties(const Component& c, const MassProperties& p) {
  require(p.m > 0.0 && std::isfinite(p.m), c, "m", "mass must be positive and finite [kg]", p.m);
  require_finite(c, "r_CM", p.r_CM);
  require_finite(c, "I", p.I);
  const double asym = (p.I - p.I.transpose()).cwiseAbs().maxCoeff();
  require(asym <= 1e-12 * (1.0 + p.I.cwiseAbs().maxCoeff()), c, "I",
          "inertia tensor must be symmetric; largest asymmetry", asym);
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Mat3d>(p.I).eigenvalues();
  require(ev(0) >= -1e-12 * (1.0 + ev(2)), c, "I",
          "inertia tensor must be positive semi-definite; smallest principal moment", ev(0));
  require(ev(0) + ev(1) >= ev(2) * (1.0 - 1e-9), c, "I",
          "principal moments violate the triangle inequality I1 + I2 >= I3; largest", ev(2));
}

}  // namespace flexframe
