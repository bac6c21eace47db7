#include "flexframe/components/joint_axis.hpp"

namespace flexframe {

AxisVars declare_axis(Declaration& d, const Component& c, const AxisParams& p, const AxisNames& n) {
  require(p.c >= 0.0 && std::isfinite(p.c), c, "c", "spring stiffness must be finite and >= 0",
          p.c);
  require(p.d >= 0.0 && std::isfinite(p.d), c, "d", "damping must be finite and >= 0", p.d);
  require(std::isfinite(p.rest), c, "rest", "spring rest position must be finite", p.rest);
  const bool free = !p.motion.has_value();
  require(free || !p.motion->jumps(), c, "axis.motion",
          "a prescribed coordinate cannot jump (a step has no finite velocity); use a ramp or a "
          "sine; step height",
          p.motion ? p.motion->value(1e300) - p.motion->value(-1e300) : 0.0);
  const std::string rate_unit = std::string(n.unit_s) + "/s";
  AxisVars k;
  const double s0 = free ? p.start : p.motion->value(0.0);
  const double v0 = free ? p.rate_start : p.motion->first(0.0);
  k.s = d.variable(n.s, n.unit_s, s0, free);
  k.v = d.variable(n.v, rate_unit, v0, free);
  k.a = d.variable(n.a, rate_unit + "2", 0.0);
  k.f = d.variable(n.f, n.unit_f, 0.0);
  if (free) {
    k.e1 = d.equations(std::string("der_") + n.s, 1, EqKind::kInternal);
    k.e2 = d.equations(std::string("der_") + n.v, 1, EqKind::kInternal);
    k.e3 = d.equations("axis_law", 1, EqKind::kInternal);
  } else {
    k.e1 = d.equations(std::string("prescribed_") + n.s, 1, EqKind::kInternal, EqLevel::kPosition);
    k.e2 = d.equations(std::string("prescribed_") + n.v, 1, EqKind::kInternal, EqLevel::kVelocity);
    k.e3 =
        d.equations(std::string("prescribed_") + n.a, 1, EqKind::kInternal, EqLevel::kAcceleration);
  }
  k.law = d.equations(std::string("axis_") + n.f, 1, EqKind::kFlow);
  return k;
}

}  // namespace flexframe
