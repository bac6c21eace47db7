// components/modal.hpp — Craig–Bampton reduction of a FlexibleBody's data: a body clamped at
// frame_a (its tangent frame), with frame_b's six deformation dofs as the interface.
//
// The N deformation coordinates q become q = Φ·η with η = (q_b, ξ):
//   - six static (constraint) modes: column k has q_b = e_k and the interior's static response
//     q_i = −K_ii⁻¹·K_ib·e_k, so a load at frame_b alone is carried exactly: the static
//     deflection under frame_b's loads is the full body's;
//   - `modes` normal modes of the interior with frame_b held (K_ii·φ = ω²·M_ii·φ), the lowest,
//     mass-normalised, zero at frame_b.
// Every invariant is reduced by the same Φ (S̄·Φ, ŪS_kl·Φ, Φᵀ·S̄_kl·Φ, Φᵀ·m_ff·Φ, Φᵀ·K·Φ, G_r·Φ,
// Φᵀ·C·Φ, Φᵀ·K_G·Φ), so the quadratic-velocity, rotary and damping terms are those of the
// displacement field S·Φ·η, not only K and M. frame_b's dofs are η's first six (u_b then θ_b), so
// its pose and the outputs u_b, theta_b keep their meaning; q[1..6+n] of a modal body are η.
#pragma once

#include <memory>
#include <string>

#include "components/flexible_body.hpp"

namespace flexframe {

/// The Craig–Bampton basis of `full` (module header).
struct ModalBasis {
  Eigen::MatrixXd phi;          ///< N × (6 + modes): q = phi·η
  Eigen::VectorXd frequencies;  ///< of the normal modes, frame_b held [Hz], ascending
};

/// @throws ParameterError naming `owner`.modes when modes < 1 or more than N − 6.
ModalBasis craig_bampton_basis(const FlexibleData& full, int modes, const std::string& owner);

/// `full` seen through `basis`: the reduced FlexibleData, frame_b's dofs first.
std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const ModalBasis& basis,
                                                    const std::string& owner);

/// η of a full deformation q (N values): the mass-weighted least-squares fit
/// (Φᵀ·M·Φ)·η = Φᵀ·M·q, exact when q lies in the basis. For start values.
Eigen::VectorXd modal_coordinates(const FlexibleData& full, const ModalBasis& basis,
                                  const Eigen::VectorXd& q);

}  // namespace flexframe
