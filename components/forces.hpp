// components/forces.hpp — external forces and torques on one frame, driven by time functions.
//
// Frames: frame_b (the point of application). No kinematic relation. Equations: 6 flow, and
// `power` [W], the power the load delivers to what frame_b is connected to (F·v or τ·ω).
// Sign convention (Modelica): the load acts on whatever frame_b is connected to, so the component's
// own cut force is its negative: frame_b.f = −(load resolved in frame_b).
//   WorldForce   force F(t) resolved in world:   f_b = −T_b·F,  t_b = 0
//   WorldTorque  torque τ(t) resolved in world:  t_b = −T_b·τ,  f_b = 0
//   FrameForce   force F(t) resolved in frame_b: f_b = −F,      t_b = 0
//   FrameTorque  torque τ(t) resolved in frame_b: t_b = −τ,     f_b = 0
#pragma once

#include <array>

#include "core/component.hpp"
#include "core/time_function.hpp"

namespace flexframe {

/// Three time functions: the components of a load vector [N or N·m].
using LoadFunctions = std::array<TimeFunction, 3>;

/// A load of the given kind; the four public components below are aliases.
template <bool IsTorque, bool InWorld>
class Load : public ComponentBase<Load<IsTorque, InWorld>> {
 public:
  struct Params {
    LoadFunctions value;  ///< components of the force [N] or torque [N·m]
  };
  Load(const std::string& name, const Params& p) : ComponentBase<Load>(name), p_(p) {}
  const char* type() const override;
  void breakpoints(std::vector<double>& out) const override {
    for (const TimeFunction& f : p_.value) f.breakpoints(out);
  }

  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    const double t = x.time();
    const Vec3d load(p_.value[0].value(t), p_.value[1].value(t), p_.value[2].value(t));
    Vec3<S> load_b;
    if constexpr (InWorld)
      load_b = x.T(frame_b) * load;  // resolve in frame_b
    else
      load_b = load.cast<S>();
    const Vec3<S> other = IsTorque ? x.f(frame_b) : x.t(frame_b);
    const Vec3<S> loaded = IsTorque ? x.t(frame_b) : x.f(frame_b);
    r.set(loaded_, Vec3<S>(loaded + load_b));  // cut flow = −load
    r.set(other_, other);                      // the other flow is zero
    // power delivered: load · (v_0 or w of frame_b), both resolved in frame_b
    const Vec3<S> rate = IsTorque ? x.w(frame_b) : Vec3<S>(x.T(frame_b) * x.v_0(frame_b));
    r.set(power_eq_, S(x(power_) - load_b.dot(rate)));
  }

 private:
  void declare(Declaration& d) override {
    loaded_ = d.equations(IsTorque ? "flow.t" : "flow.f", 3, EqKind::kFlow);
    other_ = d.equations(IsTorque ? "flow.f" : "flow.t", 3, EqKind::kFlow);
    power_ = d.variable("power", "W", 0.0);
    power_eq_ = d.equations("power", 1, EqKind::kInternal);
  }
  Params p_;
  Eqs loaded_, other_, power_eq_;
  Var power_;
};

using WorldForce = Load<false, true>;
using WorldTorque = Load<true, true>;
using FrameForce = Load<false, false>;
using FrameTorque = Load<true, false>;

}  // namespace flexframe
