#include "flexframe/components/joint_axis.hpp"

#include <cmath>

namespace flexframe {

AxisVars declare_axis(Declaration& d, const Component& c, const AxisParams& p, const AxisNames& n) {
  require(p.c >= 0.0 && std::isfinite(p.c), c, "c", "spring stiffness must be finite and >= 0",
          p.c);
  require(p.d >= 0.0 && std::isfinite(p.d), c, "d", "damping must be finite and >= 0", p.d);
  require(std::isfinite(p.rest), c, "rest", "spring rest position must be finite", p.rest);
  const bool free = !p.motion.has_value();
  // Beyond 1e6 (rad: 160,000 turns; m: 1,000 km) a joint's coordinate is a slip, and its sine or
  // its place keep no digits for the motion of a step; a prescribed motion sets both start values
  // itself, so a start given with it would be silently ignored.
  constexpr double kLargest = 1e6;
  require(std::isfinite(p.start) && std::abs(p.start) <= kLargest, c, n.s,
          std::string("start value must be finite and within ±1e6 [") + n.unit_s + "]", p.start);
  require(std::isfinite(p.rate_start) && std::abs(p.rate_start) <= kLargest, c, n.v,
          std::string("start value must be finite and within ±1e6 [") + n.unit_s + "/s]",
          p.rate_start);
  require(free || (p.start == 0.0 && p.rate_start == 0.0), c, n.s,
          "a start value is given together with a prescribed motion, which sets the start "
          "itself (s(0), ds/dt(0)); give one or the other; start",
          p.start != 0.0 ? p.start : p.rate_start);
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
