// flexframe/components/fixed_translation.hpp — frame_b rigidly offset from frame_a by r_AB,
// massless.
//
// Frames: frame_a, frame_b (same orientation). Kinematic relation frame_a -> frame_b.
// Equations: 24 kinematic, 6 flow — 30.
#pragma once

#include "flexframe/components/frame_equations.hpp"

namespace flexframe {

class FixedTranslation : public ComponentBase<FixedTranslation> {
 public:
  struct Params {
    Vec3d r_AB = Vec3d(1.0, 0.0, 0.0);  ///< frame_b origin from frame_a origin, in frame_a [m]
  };
  FixedTranslation(const std::string& name, const Params& p);
  explicit FixedTranslation(const std::string& name);
  const char* type() const override { return "FixedTranslation"; }

  Frame frame_a{this, "frame_a"};
  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    rigid_offset(x, r, e_, frame_a, frame_b, p_.r_AB);
    r.set(f_, Vec3<S>(x.f(frame_a) + x.f(frame_b)));  // massless: cut forces cancel
    r.set(t_, Vec3<S>(x.t(frame_a) + x.t(frame_b) + p_.r_AB.cast<S>().cross(x.f(frame_b))));
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  FrameEqs e_;
  Eqs f_, t_;
};

}  // namespace flexframe
