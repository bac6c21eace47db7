// flexframe/components/beam/invariants.hpp — inertia invariants of a flexible body in the floating
// frame of reference (thesis §3–4), and their computation for the 3-D beam by Gauss quadrature.
//
// A material point sits at ū = ū0 + S·q in the reference frame (frame_a), with q the N
// deformation coordinates. Everything the equations of motion need is an integral over the
// undeformed volume:
//   m = ∫ρ,  Ū = ∫ρ·ū0,  Ū_kl = ∫ρ·ū0_k·ū0_l,  ŪS_kl = ∫ρ·ū0_k·S_l (row),
//   S̄ = ∫ρ·S,  S̄_kl = ∫ρ·S_kᵀ·S_l,  m_ff = S̄_11 + S̄_22 + S̄_33,
// with S_k the k-th row of S. Together with K and C they are the data of a FlexibleBody, so a body
// whose invariants come from elsewhere (an FE model) can use the same component.
//
// The N × N invariants are sparse: a beam's are banded (each element couples its own 12 dofs), so
// storing them dense would make memory quadratic in nelm (288 MB per matrix at nelm = 1000). A
// small dense body (modal, FE) converts its matrices with sparse_from_dense().
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>

#include "flexframe/components/beam/cross_section.hpp"
#include "flexframe/core/math.hpp"

namespace flexframe {

/// Column-major compressed sparse matrix: the N × N invariants, K and C.
using SparseMatrixd = Eigen::SparseMatrix<double>;

/// The nonzero entries of `m` (exact zeros are left out, so that they create no structural
/// dependency), compressed.
SparseMatrixd sparse_from_dense(const Eigen::MatrixXd& m);

struct FlexibleInvariants {
  int n = 0;                             ///< deformation coordinates N
  double m = 0.0;                        ///< mass [kg]
  Vec3d U = Vec3d::Zero();               ///< ∫ρ·ū0 [kg·m]
  Mat3d Ukl = Mat3d::Zero();             ///< ∫ρ·ū0_k·ū0_l [kg·m²]
  std::array<Eigen::RowVectorXd, 9> US;  ///< US[3k + l] = ∫ρ·ū0_k·S_l (1 × N)
  Eigen::MatrixXd Sbar;                  ///< ∫ρ·S (3 × N)
  std::array<SparseMatrixd, 9> Skl;      ///< Skl[3k + l] = ∫ρ·S_kᵀ·S_l (N × N)
  SparseMatrixd mff, K;                  ///< mass and stiffness of the deformation (N × N)
  /// Rotary inertia that the point field ū0 + S·q does not carry (a beam's polar inertia J_x):
  /// T_extra = ½·ωᵀ·Jr·ω + ωᵀ·Gr·q̇ + ½·q̇ᵀ·Mr·q̇, ω in the reference frame; Mr is part of mff.
  Mat3d Jr = Mat3d::Zero();
  Eigen::MatrixXd Gr;  ///< 3 × N
};

/// Geometry and material of a straight prismatic beam along the x axis of frame_a.
struct BeamSpec {
  double L = 1.0;     ///< length [m]
  int nelm = 5;       ///< number of equal elements
  double E = 70e9;    ///< Young's modulus [Pa]
  double G = 26e9;    ///< shear modulus [Pa]
  double rho = 2700;  ///< density [kg/m³]
  CrossSection section = CrossSection::rectangle(0.05, 0.05);
};

/// Shape functions of the 12-dof Euler–Bernoulli element (thesis (41), thin: η = ζ = 0) at
/// ξ ∈ [0, 1]: rows u_x, u_y, u_z of the beam axis; columns the node dofs (u, v, w, θx, θy, θz)
/// of node 1, then node 2. The section's rotary inertia is kept only about the axis, as the
/// polar inertia J_x = ρ·(I_y + I_z) per length acting on ω_x + θ̇x (the Jr, Gr, Mr terms):
/// so the mass matrix is (52) and a rigid rotation of frame_a and the same rotation made of
/// deformation carry the same kinetic energy.
Eigen::Matrix<double, 3, 12> beam_shape(double xi, double l);

/// Element stiffness (thesis (51)) of an element of length l.
Eigen::Matrix<double, 12, 12> beam_element_stiffness(const BeamSpec& b, double l);

/// The invariants of one 12-dof beam element, dense and fixed-size (the members mean what those
/// of FlexibleInvariants mean).
struct BeamElementInvariants {
  using Row12 = Eigen::Matrix<double, 1, 12>;
  using Mat3x12 = Eigen::Matrix<double, 3, 12>;
  using Mat12 = Eigen::Matrix<double, 12, 12>;
  double m = 0.0;                                ///< [kg]
  Vec3d U = Vec3d::Zero();                       ///< [kg·m]
  Mat3d Ukl = Mat3d::Zero();                     ///< [kg·m²]
  std::array<Row12, 9> US;                       ///< US[3k + l]
  Mat3x12 Sbar = Mat3x12::Zero();                ///< 3 × 12
  std::array<Mat12, 9> Skl;                      ///< Skl[3k + l]
  Mat12 mff = Mat12::Zero(), K = Mat12::Zero();  ///< 12 × 12
  Mat3d Jr = Mat3d::Zero();                      ///< [kg·m²]
  Mat3x12 Gr = Mat3x12::Zero();                  ///< 3 × 12
  BeamElementInvariants() {
    US.fill(Row12::Zero());
    Skl.fill(Mat12::Zero());
  }
};

/// Invariants of element j (1-based) with its 12 dofs, by 5-point Gauss quadrature along the
/// element (the integrands are polynomials of degree <= 6).
BeamElementInvariants beam_element_invariants(const BeamSpec& b, int j);

/// x-derivatives of the transverse rows of beam_shape() at ξ for an element of length l: row 0 is
/// v' = ∂u_y/∂x, row 1 is w' = ∂u_z/∂x (columns as in beam_shape).
Eigen::Matrix<double, 2, 12> beam_shape_slope(double xi, double l);

/// Geometric stiffness of the axial force N(x) (tension positive) in a straight beam along x:
/// the potential ½·∫N·(v'² + w'²)dx gives K_G = ∫N·(S_v'ᵀ·S_v' + S_w'ᵀ·S_w')dx.
///
/// N on the undeformed axis ū0 = (x, 0, 0). There the point acceleration of frame_a's motion
/// (flexible_body.hpp) has the axial component ā_x = α_x − (ω_y² + ω_z²)·x: (ż × ū0)_x = 0 and
/// (ω × (ω × ū0))_x = ω_x·(ω·ū0) − |ω|²·x. The segment [x, L] balances the cut force −N(x) at x,
/// frame_b's force on the beam N_b (its axial component in frame_a) at L and its inertia:
///   N(x) = N_b − ρA·∫_x^L ā_x ds = N_b − ρA·α_x·(L − x) + ρA·(ω_y² + ω_z²)·(L² − x²)/2.
/// N is linear in the three load parameters (N_b, α_x, ω_y² + ω_z²), so K_G is too:
///   K_G = N_b·KG[0] + α_x·KG[1] + (ω_y² + ω_z²)·KG[2],
///   KG[0] = ∫(S_v'ᵀS_v' + S_w'ᵀS_w'),  KG[1] = −ρA·∫(L − x)·(…),  KG[2] = ρA·∫(L² − x²)/2·(…).
/// The deformation's own inertia (S·q̈, Coriolis) is left out of N: it is a first-order,
/// load-dependent geometric stiffness about the undeformed axis (docs/architecture.md).
using BeamGeometricStiffness = std::array<Eigen::Matrix<double, 12, 12>, 3>;

/// KG[0..2] of element j (1-based) of the beam b, x measured from frame_a (x = 0 at node 1), by
/// 5-point Gauss quadrature (integrands of degree <= 6: S' quadratic, N quadratic in x).
BeamGeometricStiffness beam_element_geometric_stiffness(const BeamSpec& b, int j);

/// KG[0..2] of the whole beam, reduced like beam_invariants() (N × N, node 1 removed), sparse.
std::array<SparseMatrixd, 3> beam_geometric_stiffness(const BeamSpec& b);

/// Invariants of the whole beam with the tangent reference frame at frame_a: node 1's six dofs
/// are removed, so N = 6·nelm; frame_b's dofs are the last six (u, v, w, θx, θy, θz).
/// Memory and time are linear in nelm: the N × N matrices are assembled sparse.
/// @throws ParameterError for non-positive dimensions or material constants.
FlexibleInvariants beam_invariants(const BeamSpec& b);

}  // namespace flexframe
