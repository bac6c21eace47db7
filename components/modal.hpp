// components/modal.hpp — Craig–Bampton reduction of a FlexibleBody's data: a body clamped at
// frame_a (its tangent frame), with frame_b's six deformation dofs as the interface.
//
// The N deformation coordinates q become q = Φ·η with η = (q_b, ξ):
//   - six static (constraint) modes: column k has q_b = e_k and the interior's static response
//     q_i = −K_ii⁻¹·K_ib·e_k, so a load at frame_b alone is carried exactly: the static
//     deflection under frame_b's loads is the full body's;
//   - `modes` normal modes of the interior with frame_b held (K_ii·φ = ω²·M_ii·φ), the lowest,
//     each scaled to a largest entry of 1 (its coordinate is its peak displacement, m or rad),
//     zero at frame_b; a group of equal frequencies (a square section's bending pairs) is kept
//     whole, so one more mode may be kept than asked.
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

#include <memory>
#include <string>

#include "components/flexible_body.hpp"

namespace flexframe {

/// The Craig–Bampton basis of `full` (module header).
struct ModalBasis {
  Eigen::MatrixXd phi;          ///< N × (6 + normal modes kept): q = phi·η
  Eigen::VectorXd frequencies;  ///< of the normal modes kept, frame_b held [Hz], ascending
};

/// @throws ParameterError naming `owner`.modes when modes < 1 or more than N − 6.
ModalBasis craig_bampton_basis(const FlexibleData& full, int modes, const std::string& owner);

/// `full` seen through `basis`: the reduced FlexibleData, frame_b's dofs first.
std::shared_ptr<const FlexibleData> reduce_to_modes(const FlexibleData& full,
                                                    const ModalBasis& basis,
                                                    const std::string& owner);

/// η of a full deformation q (N values): frame_b's six values exactly, and the normal modes'
/// amplitudes fitting the rest by mass-weighted least squares; exact when q lies in the basis.
/// For start values.
Eigen::VectorXd modal_coordinates(const FlexibleData& full, const ModalBasis& basis,
                                  const Eigen::VectorXd& q);

}  // namespace flexframe
