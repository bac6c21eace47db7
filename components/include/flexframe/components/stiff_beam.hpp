// flexframe/components/stiff_beam.hpp — StiffBeam: the thesis's massless, quasi-static beam (§7,
// K·q_f = Q_e^f), statically condensed onto frame_b's six dofs.
//
// Frames: frame_a (reference, x along the beam), frame_b at x = L. The interior nodes carry no
// load and no mass, so they follow frame_b statically: K* = K_bb − K_bi·K_ii⁻¹·K_ib is the exact
// tip stiffness of the nelm-element beam (for tip loads, Hermite elements are nodally exact).
// Variables: q[1..6] = (u_b, theta_b), qd[1..6] (differential); outputs u_b, theta_b.
// Equations: those of a FlexibleBody with no inertia: K*·q + C*·q̇ = Q_b, the whole-body balance
// f_a + T_relᵀ·f_b = 0, t_a + T_relᵀ·t_b + p_b × T_relᵀ·f_b = 0, and frame_b's kinematics.
// With a body at frame_b its mass gives the tip's acceleration. With loads alone at one end
// (WorldForce, FrameForce, …) the beam takes the massless form (FlexibleBody::massless_equations):
// q, q̇, q̈ algebraic, from K*·q + C*·q̇ = Q_b and its two time derivatives in the rates of the
// cut flows, which the loads state (Declaration::flow_rates); damped, q stays a state.
#pragma once

#include "flexframe/components/dyn_beam.hpp"

namespace flexframe {

class StiffBeam : public FlexibleBody {
 public:
  struct Params {
    BeamSpec beam;
    double alpha2 = 0.0;  ///< stiffness-proportional damping C* = α2·K* [s]
  };
  StiffBeam(const std::string& name, const Params& p);
  const char* type() const override { return "StiffBeam"; }
  /// A StiffBeam has no segments: the remedy is a chain of shorter ones.
  std::string large_rotation_remedy(int needed) const override;
};

/// FlexibleData of the condensed massless beam.
std::shared_ptr<const FlexibleData> stiff_beam_data(const std::string& owner, const BeamSpec& b,
                                                    double alpha2);

}  // namespace flexframe
