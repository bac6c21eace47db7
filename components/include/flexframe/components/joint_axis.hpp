// flexframe/components/joint_axis.hpp — the coordinate of a one-degree-of-freedom joint (Prismatic,
// Revolute): free, with an optional linear spring, damper and driving force, or prescribed.
//
// Variables: s (coordinate), v = ṡ, a = s̈, f (force or torque the axis applies to frame_b's side,
// positive along the axis). Equations (4):
//   free:       der(s) = v, der(v) = a, f = −c·(s − s_rest) − d·v + drive(t), f = load
//   prescribed: s = s(t), v = ṡ(t), a = s̈(t),                             f = load
// where `load` = −n·(frame_b cut force or torque), as in Modelica's joints.
#pragma once

#include <optional>
#include <string>

#include "flexframe/core/component.hpp"
#include "flexframe/core/time_function.hpp"

namespace flexframe {

struct AxisParams {
  double start = 0.0;                  ///< initial coordinate, free joints [m or rad]
  double rate_start = 0.0;             ///< initial rate, free joints [m/s or rad/s]
  double c = 0.0;                      ///< spring stiffness [N/m or N·m/rad], >= 0
  double rest = 0.0;                   ///< coordinate at which the spring is relaxed [m or rad]
  double d = 0.0;                      ///< damping [N·s/m or N·m·s/rad], >= 0
  TimeFunction drive;                  ///< external force or torque along the axis [N or N·m]
  std::optional<TimeFunction> motion;  ///< prescribed coordinate s(t); makes the joint a drive
};

/// The names of the four axis variables, e.g. {"phi", "w", "a", "tau"} for a Revolute.
struct AxisNames {
  const char *s, *v, *a, *f, *unit_s, *unit_f;
};

struct AxisVars {
  Var s, v, a, f;
  Eqs e1, e2, e3, law;
};

/// The jumps of the drive or of the prescribed motion.
inline void axis_breakpoints(const AxisParams& p, std::vector<double>& out) {
  p.drive.breakpoints(out);
  if (p.motion) p.motion->breakpoints(out);
}

AxisVars declare_axis(Declaration& d, const Component& c, const AxisParams& p, const AxisNames& n);

template <class S>
void axis_equations(const Eval<S>& x, Residual<S>& r, const AxisVars& k, const AxisParams& p,
                    const S& load) {
  const double t = x.time();
  if (p.motion) {
    r.set(k.e1, x(k.s) - p.motion->value(t));   // s = s(t)
    r.set(k.e2, x(k.v) - p.motion->first(t));   // v = ṡ(t)
    r.set(k.e3, x(k.a) - p.motion->second(t));  // a = s̈(t)
  } else {
    r.set(k.e1, x.der(k.s) - x(k.v));  // der(s) = v
    r.set(k.e2, x.der(k.v) - x(k.a));  // der(v) = a
    r.set(k.e3, x(k.f) + p.c * (x(k.s) - p.rest) + p.d * x(k.v) - p.drive.value(t));
  }
  r.set(k.law, x(k.f) - load);  // f = −n·(frame_b flow)
}

}  // namespace flexframe
