// flexframe/components/forces.hpp — external forces and torques on one frame, driven by time
// functions.
//
// Frames: frame_b (the point of application). No kinematic relation. Equations: 6 flow, and
// `power` [W], the power the load delivers to what frame_b is connected to (F·v or τ·ω).
// At the loaded end of a massless body (Declaration::wants_flow_rates) also the first and second
// time derivatives of the cut flows, der(frame_b.f) ..., and their 12 equations.
// Sign convention (Modelica): the load acts on whatever frame_b is connected to, so the component's
// own cut force is its negative: frame_b.f = −(load resolved in frame_b).
//   WorldForce   force F(t) resolved in world:   f_b = −T_b·F,  t_b = 0
//   WorldTorque  torque τ(t) resolved in world:  t_b = −T_b·τ,  f_b = 0
//   FrameForce   force F(t) resolved in frame_b: f_b = −F,      t_b = 0
//   FrameTorque  torque τ(t) resolved in frame_b: t_b = −τ,     f_b = 0
#pragma once

#include <array>

#include "flexframe/core/component.hpp"
#include "flexframe/core/taylor.hpp"
#include "flexframe/core/time_function.hpp"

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
    if (rates_ >= 0) rate_equations(x, r);
  }
  /// A load's flows depend on time and frame_b's orientation only: it can differentiate them.
  bool states_flow_rates() const override { return true; }

 private:
  void declare(Declaration& d) override {
    loaded_ = d.equations(IsTorque ? "flow.t" : "flow.f", 3, EqKind::kFlow);
    other_ = d.equations(IsTorque ? "flow.f" : "flow.t", 3, EqKind::kFlow);
    power_ = d.variable("power", "W", 0.0);
    power_eq_ = d.equations("power", 1, EqKind::kInternal);
    rates_ = -1;
    if (d.wants_flow_rates(frame_b)) {
      rates_ = d.flow_rates(frame_b);
      rate_eqs_ = d.equations("der(flow)", 6, EqKind::kFlow);
      rate2_eqs_ = d.equations("der(der(flow))", 6, EqKind::kFlow);
    }
  }
  /// The first and second time derivatives of the flow equations, from T's rates
  /// Ṫ = −w̃·T, T̈ = (w̃·w̃ − z̃)·T and the time functions' own derivatives (Taylor-mode).
  template <class S>
  void rate_equations(const Eval<S>& x, Residual<S>& r) const {
    using T2 = Taylor2<S>;
    const double t = x.time();
    Vec3<T2> load;
    for (int k = 0; k < 3; ++k) {
      const TimeFunction& f = p_.value[k];
      load(k) = T2::from_rates(S(f.value(t)), S(f.first(t)), S(f.second(t)));
    }
    Vec3<T2> load_b = load;
    if constexpr (InWorld) {
      const Mat3<S> T = x.T(frame_b);
      const Mat3<S> W = skew<S>(x.w(frame_b));
      const Mat3<S> Td = -W * T;
      const Mat3<S> Tdd = (W * W - skew<S>(x.z(frame_b))) * T;
      Mat3<T2> Tt;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Tt(i, j) = T2::from_rates(T(i, j), Td(i, j), Tdd(i, j));
      load_b = Tt * load;
    }
    const int loaded = rates_ + (IsTorque ? 3 : 0), other = rates_ + (IsTorque ? 0 : 3);
    for (int order = 1; order <= 2; ++order) {
      const Eqs e = order == 1 ? rate_eqs_ : rate2_eqs_;
      const int level = 6 * (order - 1);
      for (int k = 0; k < 3; ++k) {
        r(e, k) = x(Var{loaded + level + k}) + load_b(k).rate(order);  // cut flow = -load
        r(e, 3 + k) = x(Var{other + level + k});
      }
    }
  }
  Params p_;
  Eqs loaded_, other_, power_eq_, rate_eqs_, rate2_eqs_;
  Var power_;
  int rates_ = -1;  // first of frame_b's 12 flow rates, when the assembler asks for them
};

using WorldForce = Load<false, true>;
using WorldTorque = Load<true, true>;
using FrameForce = Load<false, false>;
using FrameTorque = Load<true, false>;

}  // namespace flexframe
