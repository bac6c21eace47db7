// flexframe/components/fixed.hpp — Fixed and World: frame_b held at rest in the world.
//
// Frames: frame_b. Kinematic relation: source (prescribes frame_b's node).
// Equations: 24 kinematic (r_0 = r, T = T0, v_0 = w = a_0 = z = 0). The cut force and torque at
// frame_b are whatever the rest of the model needs: the ground absorbs them.
#pragma once

#include "flexframe/components/frame_equations.hpp"

namespace flexframe {

class Fixed : public ComponentBase<Fixed> {
 public:
  struct Params {
    Vec3d r = Vec3d::Zero();      ///< position of frame_b in world [m]
    Mat3d T = Mat3d::Identity();  ///< orientation of frame_b: maps world vectors into frame_b
  };
  Fixed(const std::string& name, const Params& p);
  explicit Fixed(const std::string& name);
  const char* type() const override { return "Fixed"; }
  bool time_invariant() const override { return true; }

  Frame frame_b{this, "frame_b"};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    frame_at_rest(x, r, eq_, frame_b, p_.r, p_.T);
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  FrameEqs eq_;
};

/// The inertial frame and gravity. frame_b sits at the origin with world orientation; it may stay
/// unconnected (a model needs a World for gravity, not necessarily for support).
class World : public ComponentBase<World> {
 public:
  struct Params {
    Vec3d g = Vec3d(0.0, -9.81, 0.0);  ///< gravity acceleration, resolved in world [m/s²]
  };
  World(const std::string& name, const Params& p);
  explicit World(const std::string& name);
  const char* type() const override { return "World"; }
  bool time_invariant() const override { return true; }
  const Vec3d* gravity() const override { return &p_.g; }

  Frame frame_b{this, "frame_b", /*optional=*/true};

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    frame_at_rest(x, r, eq_, frame_b, Vec3d::Zero(), Mat3d::Identity());
  }

 private:
  void declare(Declaration& d) override;
  Params p_;
  FrameEqs eq_;
};

}  // namespace flexframe
