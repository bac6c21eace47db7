#include "flexframe/components/revolute.hpp"

namespace flexframe {

Revolute::Revolute(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  edge(frame_a, frame_b);
}

void Revolute::declare(Declaration& d) {
  require_finite(*this, "n", p_.n);
  require(p_.n.norm() > 1e-12, *this, "n", "axis must be nonzero; |n| is", p_.n.norm());
  n_ = p_.n.normalized();
  e_ = declare_frame_equations(d, "kin");
  f_ = d.equations("flow.f", 3, EqKind::kFlow);
  t_ = d.equations("flow.t", 3, EqKind::kFlow);
  k_ = declare_axis(d, *this, p_.axis, {"phi", "w", "a", "tau", "rad", "N.m"});
}

Revolute::Revolute(const std::string& name) : Revolute(name, Params{}) {}

}  // namespace flexframe
