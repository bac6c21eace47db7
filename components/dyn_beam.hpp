// components/dyn_beam.hpp — DynBeam: the thesis's dynamic 3-D Euler–Bernoulli beam, a
// FlexibleBody whose invariants come from nelm equal beam elements (components/beam/).
//
// Frames: frame_a at x = 0 (the tangent reference frame: node 1 clamped to it), frame_b at x = L
// (node nelm + 1). The beam axis is frame_a's x axis; h of a rectangle lies along y, w along z.
// Parameters: L [m], nelm, E [Pa], G [Pa], rho [kg/m³], cross section, Rayleigh damping
// C = α1·m_ff + α2·K given as (α1 [1/s], α2 [s]) or as (ζ, f1 [Hz], f2 [Hz]) (thesis (48), (50)).
// Option `stiffening` (off by default): the geometric stiffness of the axial force from frame_a's
// motion and frame_b's axial load (components/beam/invariants.hpp, beam_geometric_stiffness), so
// that a spinning beam stiffens instead of softening (docs/architecture.md).
// Outputs: u_b[1..3] [m] and theta_b[1..3] [rad], frame_b's displacement and small rotation
// relative to frame_a, resolved in frame_a.
#pragma once

#include "components/flexible_body.hpp"

namespace flexframe {

/// Rayleigh damping C = α1·m_ff + α2·K.
struct RayleighDamping {
  double alpha1 = 0.0;  ///< mass-proportional [1/s]
  double alpha2 = 0.0;  ///< stiffness-proportional [s]
  /// Damping ratio ζ at both f1 and f2 [Hz] (thesis (50)): ζ = α1/(2ω) + α2·ω/2 at ω = 2π·f.
  static RayleighDamping from_ratio(double zeta, double f1, double f2);
};

class DynBeam : public FlexibleBody {
 public:
  struct Params {
    BeamSpec beam;
    RayleighDamping damping;
    bool stiffening = false;            ///< add the geometric stiffness of the axial force N(x)
    Eigen::VectorXd q_start, qd_start;  ///< initial deformation and rate, N = 6·nelm (or empty)
    RootStart start;                    ///< initial rigid state of frame_a, if the beam is a root
  };
  DynBeam(const std::string& name, const Params& p);
  const char* type() const override { return "DynBeam"; }
  const BeamSpec& beam() const { return beam_; }

 private:
  BeamSpec beam_;
};

/// The FlexibleData of a beam: invariants, damping, frame_b at the last node, and with
/// `stiffening` the geometric stiffness matrices KG.
std::shared_ptr<const FlexibleData> beam_data(const std::string& owner, const BeamSpec& b,
                                              const RayleighDamping& damping,
                                              bool stiffening = false);

}  // namespace flexframe
