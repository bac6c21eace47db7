#include "flexframe/components/fixed_rotation.hpp"

namespace flexframe {

FixedRotation::FixedRotation(const std::string& name, const Params& p)
    : ComponentBase(name), p_(p), R_rel_(Mat3d::Identity()) {
  // declare() refuses a zero or non-finite axis; until then R_rel is the identity
  const double norm = p.n.norm();
  if (std::isfinite(norm) && norm > 1e-12 && std::isfinite(p.angle))
    R_rel_ = planar_rotation<double>(p.n / norm, p.angle);
  edge(frame_a, frame_b);
}

void FixedRotation::declare(Declaration& d) {
  require_finite(*this, "r", p_.r);
  require_finite(*this, "n", p_.n);
  require(p_.n.norm() > 1e-12, *this, "n", "axis must be nonzero; |n| is", p_.n.norm());
  require(std::isfinite(p_.angle), *this, "angle", "must be finite [rad]", p_.angle);
  e_ = declare_frame_equations(d, "kin");
  f_ = d.equations("flow.f", 3, EqKind::kFlow);
  t_ = d.equations("flow.t", 3, EqKind::kFlow);
}

FixedRotation::FixedRotation(const std::string& name) : FixedRotation(name, Params{}) {}

}  // namespace flexframe
