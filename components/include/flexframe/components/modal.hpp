// flexframe/components/modal.hpp — Craig–Bampton reduction of a FlexibleBody's data: a body clamped
// at frame_a (its tangent frame), with frame_b's six deformation dofs as the interface.
//
// The N deformation coordinates q become q = Φ·η with η = (q_b, ξ):
//   - six static (constraint) modes: column k has q_b = e_k and the interior's static response
//     q_i = −K_ii⁻¹·K_ib·e_k, so a load at frame_b alone is carried exactly: the static
//     deflection under frame_b's loads is the full body's;
//   - `modes` normal modes of the interior with frame_b held (K_ii·φ = ω²·M_ii·φ), the lowest,
//     each scaled to a largest entry of 1 (its coordinate is its peak displacement, m or rad),
//     zero at frame_b; a group of equal frequencies (a square section's bending pairs) is kept
//     whole, so one more mode may be kept than asked.
// The normal modes are chosen by count, by a cut-off frequency (every held mode up to f_max), or
// by an error target (`auto`: the fewest whose TruncationCheck estimates meet mode_tol).
// Statics under loads at frame_b alone are the full body's exactly (the interior's static
// response is a static mode), but not with the geometric stiffness K_G, whose load-dependent
// K + K_G the static modes of K do not solve (a compressive N_b of a third of the buckling load
// moves the tip by 1.7e-6 of itself with 6 normal modes, 1.1e-3 with 1), nor under distributed
// loads (gravity) inside the body.
// Every invariant is reduced by the same Φ (S̄·Φ, ŪS_kl·Φ, Φᵀ·S̄_kl·Φ, Φᵀ·m_ff·Φ, Φᵀ·K·Φ, G_r·Φ,
// Φᵀ·C·Φ, Φᵀ·K_G·Φ), so the quadratic-velocity, rotary and damping terms are those of the
// displacement field S·Φ·η, not only K and M. frame_b's dofs are η's first six (u_b then θ_b), so
// its pose and the outputs u_b, theta_b keep their meaning; q[1..6+n] of a modal body are η.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "flexframe/components/flexible_body.hpp"

namespace flexframe {

/// `modes = auto` as a count parameter (DynBeam::Params::modes, FeBody::Params::modes).
inline constexpr int kAutoModes = -1;

/// How the normal modes are chosen; exactly one of the three is set.
struct ModeSelection {
  int count = 0;       ///< n >= 1: the n lowest (a pair of equal frequencies kept whole)
  double f_max = 0.0;  ///< > 0: every normal mode up to f_max [Hz] (none, only the static modes)
  /// > 0: `auto`, the fewest modes that meet both truncation criteria (TruncationCheck) at tol
  double tol = 0.0;
};

/// A-priori estimates of what a basis leaves out, each relative (TruncationCheck).
struct TruncationEstimate {
  /// static correction: the largest relative energy-norm error of the static response to the
  /// six rigid-body inertia loads of frame_a's motion (frame_b's loads are exact by construction)
  double static_error = 0.0;
  /// frequency: the tip error, relative, of the modes of the body (frame_b free) that the basis
  /// carries at a wrong frequency or only in part
  double frequency_error = 0.0;
  int worst_mode = -1;         ///< the largest contributor's rank in the free-tip body, or -1
  double worst_frequency = 0;  ///< its frequency in the full body [Hz]
};

/// The selection a component's parameters ask for: modes n >= 1, or kAutoModes with mode_tol,
/// or modes 0 with f_max > 0.
/// @throws ParameterError naming `owner`.modes or .f_max (both given, a negative count).
ModeSelection mode_selection(int modes, double f_max, double mode_tol, const std::string& owner);

/// The Craig–Bampton basis of `full` (module header).
struct ModalBasis {
  Eigen::MatrixXd phi;          ///< N × (6 + normal modes kept): q = phi·η
  Eigen::VectorXd frequencies;  ///< of the normal modes kept, frame_b held [Hz], ascending
  std::string choice;           ///< how they were chosen, one line (for `flexframe structure`)
  TruncationEstimate estimate;  ///< for an `auto` choice
};

/// One line for `flexframe structure`: "<owner>: modal, 6 static modes of frame_b + n normal
/// modes with frame_b held (f1, f2, ... Hz); <how they were chosen>".
std::string modal_note(const std::string& owner, const ModalBasis& basis);

/// @throws ParameterError naming `owner`.modes when modes < 1 or more than N − 6.
ModalBasis craig_bampton_basis(const FlexibleData& full, int modes, const std::string& owner);

/// The basis the selection asks for; with `tol`, the smallest whose TruncationCheck estimates
/// are both <= tol (all N − 6 normal modes if none smaller is).
/// @throws ParameterError naming `owner`.modes, .f_max or .mode_tol.
ModalBasis craig_bampton_basis(const FlexibleData& full, const ModeSelection& selection,
                               const std::string& owner);

/// The two truncation criteria of `modes = auto`, against the full body clamped at frame_a
/// with frame_b free. Load cases, in four families of three: unit forces and unit torques at
/// frame_b along each axis; the inertia loads −∫ρ·Sᵀ·ā of a unit acceleration α and a unit
/// angular acceleration ż of frame_a along each axis (ā = α, ā = ż × ū0 with the rotary term
/// G_r). Tip response: frame_b's (u_b, L·θ_b), L = |p0_b|, so that one norm weighs translation
/// and rotation alike; each case is measured against the largest static tip response of its
/// family (a beam's axial tip displacement, 1e-3 of its bending one under the same force, is
/// not resolved to mode_tol of itself).
/// - Static correction: the static response's tip is exact under any load (reciprocity: the
///   static modes are the tip's influence functions, and the reduced statics are Galerkin's),
///   so the criterion measures the whole field, ‖u − u_reduced‖_K / ‖u‖_K of the static
///   responses in the energy norm, largest over the cases (each against the largest ‖u‖_K of
///   its family): zero for frame_b's loads, for the inertia loads what the interior's normal
///   modes fail to span, the part of the deformed shape whose inertia the reduced body lacks.
/// - Frequency: mode j of the full body (mass-normalised φ_j, ω_j, ζ_j = φ_jᵀ·C·φ_j/(2·ω_j))
///   carries the share s_j = |φ_jᵀ·f|·‖φ_j,tip‖/ω_j² of case f's static tip response (largest
///   over the cases), the amplitude of its oscillation after a step of f. The reduced body
///   carries it in the reduced mode (or group of equal frequencies) of largest modal assurance
///   MAC_j = Σ(φ_jᵀ·m_ff·Φ·ψ_k)², at the relative frequency error ε_j. A frequency error drifts
///   the mode's phase by ε_j·ω_j·t, at most ε_j/(e·ζ_j) while it decays (an undamped mode is
///   taken to ring kRingingPeriods periods); a shape error leaves (1 − MAC_j) of its
///   oscillation, which overshoots the static response by exp(−π·ζ_j/√(1 − ζ_j²)), out. The
///   estimate is Σ_j s_j·min(2, ε_j·span_j + overshoot_j·(1 − MAC_j)).
/// Groups of equal frequency (1e-8) count as one mode: the share of their summed static tip
/// response, their mean MAC, so that the rotation rounding gives a square section's pairs does
/// not change the estimate.
/// Neither estimate includes the geometric stiffness K_G (`stiffening`), whose load-dependent
/// K + K_G the static modes of K do not solve.
/// Cost: building it solves the full body's dense eigenproblem, O(N³) (0.3 s at nelm = 100),
/// and keeps N² doubles; each estimate is O(N²·r) for a basis of r columns, so the search of
/// `auto`, one estimate per group of held modes, grows like N⁴ for a tight mode_tol.
class TruncationCheck {
 public:
  /// How long an undamped mode is taken to ring, for the phase its frequency error drifts.
  static constexpr double kRingingPeriods = 10.0;
  explicit TruncationCheck(const FlexibleData& full);
  TruncationEstimate estimate(const Eigen::MatrixXd& phi) const;

 private:
  /// Modes of the full body of one frequency (a square section's bending pair), 1e-8.
  struct Group {
    int first = 0, size = 1;  // ranks, 0-based
    double omega = 0.0;       // [rad/s]
    double share = 0.0;       // s, the largest over the cases
    double overshoot = 0.0;   // exp(−π·ζ/√(1 − ζ²)), 0 when over-damped
    double span = 0.0;        // the phase a frequency error acts over [rad]
  };
  SparseMatrixd K_, mff_;         // of the full body (copies: a check outlives its data)
  Eigen::MatrixXd loads_;         // N × cases
  Eigen::MatrixXd static_full_;   // N × cases: K⁻¹·f
  Eigen::MatrixXd tip_full_;      // 6 × cases, weighted
  Eigen::VectorXd scale_;         // per case: the largest weighted tip response of its family
  Eigen::VectorXd energy_full_;   // per case: fᵀ·K⁻¹·f, the static response's ‖u‖²_K
  Eigen::VectorXd energy_scale_;  // per case: the largest of its family
  Eigen::MatrixXd m_phi_;         // m_ff·φ of the full body's modes, N × N
  std::vector<Group> groups_;
  Eigen::Matrix<double, 6, 1> w_;  // tip weights (1, 1, 1, L, L, L)
  std::array<int, 6> tip_{};       // frame_b's dofs
};

/// Static condensation of the dofs `condensed` (indices into q, none of frame_b's): they keep
/// no dynamics of their own but follow the others quasi-statically, q_c = −K_cc⁻¹·K_cr·q_r, so
/// their inertia is carried only as the retained dofs drag them (Guyan). The columns: frame_b's
/// six dofs, then the other retained dofs in their order, each with the condensed response;
/// sparse (only the retained dofs the condensed ones couple to get a response), so a fine mesh
/// costs O(N). Statics under loads on the retained dofs are exact; the reduced mass Φᵀ·m_ff·Φ
/// stays positive definite (Φ has full column rank), so the body stays an ODE in its
/// coordinates and the DAE's index is unchanged.
/// @throws ParameterError naming `owner`.quasi_static when a condensed dof is frame_b's or K_cc
///   is not positive definite.
SparseMatrixd static_condensation_basis(const FlexibleData& full, const std::vector<int>& condensed,
                                        const std::string& owner);

/// The `count` lowest frequencies [Hz] of K·x = ω²·M·x (K positive definite, sparse), ascending,
/// by subspace iteration with a sparse factorisation of K: for FE bodies too large for a dense
/// eigensolver. Converged to 1e-12 relative, or after 500 iterations (the last estimate).
Eigen::VectorXd lowest_frequencies(const SparseMatrixd& K, const SparseMatrixd& M, int count);

/// `full` seen through `basis`: the reduced FlexibleData, frame_b's dofs first.
std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const ModalBasis& basis,
                                                    const std::string& owner);
/// The same through any basis whose first six columns are frame_b's dofs (sparse).
std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const SparseMatrixd& phi,
                                                    const std::string& owner);

/// η of a full deformation q (N values): frame_b's six values exactly, and the normal modes'
/// amplitudes fitting the rest by mass-weighted least squares; exact when q lies in the basis.
/// For start values.
Eigen::VectorXd modal_coordinates(const FlexibleData& full, const ModalBasis& basis,
                                  const Eigen::VectorXd& q);

}  // namespace flexframe
