// flexframe/components/dyn_beam.hpp — DynBeam: the thesis's dynamic 3-D Euler–Bernoulli beam, a
// FlexibleBody whose invariants come from nelm equal beam elements (components/beam/), optionally
// split into a chain of `segments` FFRF sub-beams for large rotations.
//
// Frames: frame_a at x = 0 (the tangent reference frame: node 1 clamped to it), frame_b at x = L
// (node nelm + 1 of the last segment). The beam axis is frame_a's x axis; h of a rectangle lies
// along y, w along z.
// Parameters: L [m] (the whole beam), nelm (elements per segment), segments (n >= 1: sub-beams of
// length L/n, each with its own tangent frame; n·nelm elements in all), E [Pa], G [Pa],
// rho [kg/m³], cross section, damping C = α1·m_ff + α2·K per segment given as (α1 [1/s],
// α2 [s]), as strain-rate damping ζ at f [Hz] (RayleighDamping::material, α1 = 0), or as the
// thesis's Rayleigh fit ζ at f1 and f2 [Hz] (thesis (48), (50)); the torque port at frame_b
// (exact_torque_port).
// Option `stiffening` (off by default): the geometric stiffness of the axial force from frame_a's
// motion and frame_b's axial load (flexframe/components/beam/invariants.hpp,
// beam_geometric_stiffness), so that a spinning beam stiffens instead of softening
// (docs/architecture.md). Segments: each is linear in its own frame, so the beam's elastic rotation
// may grow as long as each segment's stays below FlexibleBody::kRotationLimit = 0.1 rad
// (check_solution warns); a uniformly bent beam's tip is then off by about L·θ_seg²/6. segments = 1
// is the thesis's beam. Option `modes` (0 by default: the full FE beam): n >= 1 keeps frame_b's six
// static modes and n normal modes per segment (flexframe/components/modal.hpp); `f_max` keeps every
// normal mode up to that frequency; modes = kAutoModes (`auto`) the fewest meeting `mode_tol`. q
// and qd are then the modal coordinates, frame_b's six first. Option `quasi_static` (with the full
// beam): the interior nodes' axial and torsion dofs follow the others statically (Guyan
// condensation): the beam keeps its bending dofs, and its axial and torsion motion only through
// frame_b's two, whose frequencies rise by the Rayleigh quotient of the static shape (√3/(π/2)
// = 1.10 for a uniform cantilever), while the interior's nelm − 1 axial and nelm − 1 torsion modes
// are gone (up to 112 kHz axially at nelm 40 for the thesis beam). q and qd are frame_b's six dofs,
// then the interior's bending dofs. Outputs: u_b[1..3] [m] and theta_b[1..3] [rad], frame_b's
// displacement and rotation (Cardan angles x, y, z) relative to frame_a, resolved in frame_a — for
// segments = 1 the deformation dofs themselves; for n > 1 also segment[j].u_b and
// segment[j].theta_b, segment j's own. Equations, N = 6·nelm per segment (6 + the normal modes kept
// for a modal beam): n·(2N + 36), + 6 for n > 1, + 3 energy (flexframe/components/
// flexible_body.hpp).
#pragma once

#include <utility>

#include "flexframe/components/flexible_body.hpp"
#include "flexframe/components/modal.hpp"

namespace flexframe {

/// Damping of the deformation, C = α1·m_ff + α2·K.
///
/// α2·K alone is strain-rate (Kelvin–Voigt) damping, a property of the material: K·q̇ is the rate
/// of the element strains, the same whichever end is frame_a and however the beam is cut into a
/// chain (material()). α1·m_ff damps the velocities relative to frame_a, the beam's tangent frame:
/// the same beam is then damped differently when it is clamped at frame_b instead of frame_a, or
/// cut into pieces (each piece has its own frame_a). That is the thesis's Rayleigh damping
/// (from_ratio()), kept for its test models.
struct RayleighDamping {
  double alpha1 = 0.0;  ///< mass-proportional [1/s], relative to frame_a
  double alpha2 = 0.0;  ///< stiffness-proportional, strain-rate [s]
  /// Damping ratio ζ at both f1 and f2 [Hz] (thesis (50)): ζ = α1/(2ω) + α2·ω/2 at ω = 2π·f.
  static RayleighDamping from_ratio(double zeta, double f1, double f2);
  /// Strain-rate damping with ratio ζ at f [Hz]: α1 = 0, α2 = 2ζ/ω (ζ grows like ω above f).
  static RayleighDamping material(double zeta, double f);
  /// Whether this damping is a material property (no term relative to frame_a).
  bool is_material() const { return alpha1 == 0.0; }
};

class DynBeam : public FlexibleBody {
 public:
  /// Params::modes for `modes = auto`.
  static constexpr int kAutoModes = flexframe::kAutoModes;
  /// What the constructor derives from Params: the body's parameters, the normal modes'
  /// frequencies and how they were chosen (dyn_beam.cpp).
  struct Modal;
  struct Params {
    BeamSpec beam;
    RayleighDamping damping;
    /// frame_b's torque as the exact-power Q_θ = H(θ)ᵀ·t_b (true) or the thesis's T_relᵀ·t_b
    /// (false; FlexibleData::exact_torque_port)
    bool exact_torque_port = true;
    bool stiffening = false;  ///< add the geometric stiffness of the axial force N(x)
    int segments = 1;         ///< FFRF sub-beams in a chain, >= 1; beam.nelm elements each
    /// 0: the full FE beam; n >= 1: Craig–Bampton, frame_b's six static modes and the n lowest
    /// normal modes with frame_b held (a degenerate pair kept whole), per segment
    /// (flexframe/components/modal.hpp); kAutoModes: the fewest meeting mode_tol
    int modes = 0;
    /// > 0 (with modes = 0): a modal beam keeping every normal mode up to f_max [Hz]
    double f_max = 0.0;
    /// the error target of modes = kAutoModes (TruncationCheck in flexframe/components/modal.hpp)
    double mode_tol = 1e-3;
    /// with modes = 0 and f_max = 0: the axial and torsion dofs of the interior nodes condensed
    /// statically (static_condensation_basis in flexframe/components/modal.hpp), no dynamics of
    /// their own
    bool quasi_static = false;
    /// initial deformation and rate, 6·nelm per segment, each in its own frame_a (or empty); a
    /// modal beam starts from their mass-weighted projection on its modes
    Eigen::VectorXd q_start, qd_start;
    RootStart start;  ///< initial rigid state of frame_a, if the beam is a root
  };
  DynBeam(const std::string& name, const Params& p);
  const char* type() const override { return "DynBeam"; }
  /// The whole beam (length L, nelm elements per segment).
  const BeamSpec& beam() const { return beam_; }
  /// A modal beam's normal-mode frequencies with frame_b held [Hz] (empty for the full beam).
  const Eigen::VectorXd& mode_frequencies() const { return frequencies_; }
  void describe(std::vector<std::string>& lines) const override;
  /// FlexibleBody's node outputs, then shape.height and shape.width [m]: the rectangle with the
  /// section's A, I_z and I_y (h = √(12·I_z/A) along y, w = √(12·I_y/A) along z; the section
  /// itself for a rectangle), how `flexframe view` draws it.
  std::vector<std::string> derived_output_names() const override;
  void derived_outputs(const Eval<double>& x, double* out) const override;

 private:
  DynBeam(const std::string& name, const Params& p, Modal body);
  BeamSpec beam_;
  Eigen::VectorXd frequencies_;
  std::string choice_;  // the line describe() shows: the modes kept and how they were chosen
  bool quasi_static_ = false;
};

/// The dofs `quasi_static` condenses in a beam (or segment) of nelm elements: the axial u and
/// the torsion θx of the interior nodes 2 .. nelm, indices into beam_invariants' q.
std::vector<int> quasi_static_dofs(int nelm);

/// The nodes of a beam of nelm elements along frame_a's x axis, as FlexibleData::nodes: node 1
/// at x = 0 (clamped to frame_a), node k + 1 with the full beam's dofs 6·(k − 1) .. 6·(k − 1) + 5.
FlexibleData::Nodes beam_nodes(const BeamSpec& b);

/// The FlexibleData of a beam (or of one segment): invariants, damping, frame_b at the last node,
/// and with `stiffening` the geometric stiffness matrices KG.
std::shared_ptr<const FlexibleData> beam_data(const std::string& owner, const BeamSpec& b,
                                              const RayleighDamping& damping,
                                              bool exact_torque_port = true,
                                              bool stiffening = false);

}  // namespace flexframe
