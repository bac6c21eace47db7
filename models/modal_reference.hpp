// models/modal_reference.hpp — an exact reference for clamped-beam scenes: modal superposition of
// the linearised beam, built from the assembled model's own data.
//
// Scenes: one FlexibleBody (one segment, no geometric stiffening), its frame_a either clamped (a
// World or Fixed at its node) or carried by a Prismatic with a prescribed sine motion from a
// clamped node; at frame_b nothing or loads (WorldForce, WorldTorque, FrameForce, FrameTorque)
// that are constant from the start (steps); gravity from the World. Loads at frame_a's node go
// into the clamp or the drive and never reach the beam: they are allowed and ignored. Everything is
// read from the components: the beam's FlexibleData (K, m_ff, C, S̄, frame_b's dofs), and the loads,
// the clamp's pose and the prismatic's motion by evaluating those components' own residuals at
// chosen values of their variables (the residual is the only public view of their time functions).
//
// Equations. With frame_a's angular velocity and acceleration zero (a clamp or a prismatic keeps
// the orientation T_a), the elastic equations of flexframe/components/flexible_body.hpp reduce to
//   m_ff·q̈ + C·q̇ + K·q = Q_b − S̄ᵀ·α,   α = T_a·(a_0,a − g),
// with Q_b frame_b's load resolved in frame_a on the dofs u_b and theta_b (to first order in the
// tip rotation: T_rel ≈ I, H ≈ I). The inertial terms in ω and ż vanish, so with the thesis's
// torque port (exact_port = 0: Q_θ = T_relᵀ·t_b, and Q_u = T_relᵀ·T_b·F = T_a·F for a world
// force) these equations are the model's own, exactly; with the exact-power port
// Q_θ = H(θ)ᵀ·T_rel·T_a·τ differs from T_a·τ at first order in θ (relative).
//
// Solution: K·φ = ω²·m_ff·φ (dense, Eigen's GeneralizedSelfAdjointEigenSolver; φᵀ·m_ff·φ = I);
// modal damping φᵀ·C·φ must be diagonal (C = α1·m_ff + α2·K: the thesis's Rayleigh and the
// material damping), else the reference refuses. Each mode x'' + 2ζω·x' + ω²·x = p(t) from rest
// is solved in closed form for a step and for a sine (the full transient), under-, critically and
// over-damped, in forms without cancellation (modal_free_response()).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "flexframe/core/dae.hpp"
#include "flexframe/core/model.hpp"

namespace flexframe {

/// Free responses of x'' + 2ζω·x' + ω²·x = 0 at time t >= 0: g with g(0) = 0, g'(0) = 1 (the
/// impulse response), its rate gd = g', and c = e^{−ζωt}·cos(ω_d·t) (cosh for ζ > 1), so that
/// h = c + ζω·g is the response with h(0) = 1, h'(0) = 0 and h' = −ω²·g.
struct ModalFree {
  double c = 0.0, g = 0.0, gd = 0.0;
};
ModalFree modal_free_response(double omega, double zeta, double t);

/// x and x' of one mode x'' + 2ζω·x' + ω²·x = p, from rest at t = 0, for a unit step p = 1.
Eigen::Vector2d modal_step_response(double omega, double zeta, double t);

/// x and x' of one mode from rest at t = 0 under p = F_s·sin(Ω·t) + F_c·cos(Ω·t).
/// @throws ModelError for an undamped mode in resonance (ω = Ω, ζ = 0).
Eigen::Vector2d modal_sine_response(double omega, double zeta, double Omega, double F_s, double F_c,
                                    double t);

/// The output times of `flexframe run`: t_start, every dt_out after it, and t_end.
std::vector<double> output_times(double t_start, double t_end, double dt_out);

class ModalReference {
 public:
  /// Reads the scene from `model`, which `dae` was assembled from (so its components are
  /// declared); the motion starts from rest at t_start.
  /// @throws ModelError naming the component and the reason for a scene it cannot do.
  ModalReference(const Model& model, const Dae& dae, double t_start = 0.0);

  /// Column names, those of `flexframe run` (in its order): the beam's q, qd, u_b, theta_b and
  /// frame_b.r_0 (and frame_a.r_0).
  const std::vector<std::string>& names() const { return names_; }
  /// One row of values at time t >= t_start, in the order of names().
  void evaluate(double t, double* out) const;
  /// @throws ModelError if an input differs at one of `times` from what the reference assumes
  ///   (a load that is not constant, a motion that is not the fitted sine).
  void check_inputs(const std::vector<double>& times) const;

  const Eigen::VectorXd& omega() const { return omega_; }  ///< [rad/s], ascending
  const Eigen::VectorXd& zeta() const { return zeta_; }    ///< modal damping ratios
  /// The largest |φᵢᵀ·C·φⱼ| (i ≠ j) relative to √(cᵢᵢ·cⱼⱼ) over the mode pairs.
  double damping_coupling() const { return coupling_; }
  /// The beam component's name.
  const std::string& beam() const { return beam_; }
  /// The generalised load of the steps and gravity on the deformation dofs, Q_b − S̄ᵀ·α [N|N·m].
  const Eigen::VectorXd& step_load() const { return q_step_; }
  /// Whether frame_a is driven by a prescribed motion (a Prismatic).
  bool base_motion() const { return base_; }
  /// One paragraph: the scene, the modes (how many over-damped), the forcing.
  std::string describe() const;

 private:
  std::string beam_;
  int n_ = 0;
  Eigen::MatrixXd phi_;  // mass-normalised modes, one per column
  Eigen::VectorXd omega_, zeta_;
  Eigen::VectorXd q_step_;  // generalised force of the constant loads and gravity
  Eigen::VectorXd p_step_;  // its modal force
  Eigen::VectorXd p_base_;  // modal force per unit base acceleration s''(t) [per m/s²]
  double coupling_ = 0.0;
  double t0_ = 0.0;
  // frame_a's pose: r_a(t) = r_a0 + d·(s(t) − s(t0)), T_a fixed; s(τ) = c + a_s·sin Ωτ + a_c·cos Ωτ
  Eigen::Vector3d r_a0_ = Eigen::Vector3d::Zero(), d_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d T_a_ = Eigen::Matrix3d::Identity();
  bool base_ = false;
  double Omega_ = 0.0, a_s_ = 0.0, a_c_ = 0.0, s_c_ = 0.0;
  Eigen::Vector3d p0_b_ = Eigen::Vector3d::Zero();
  std::array<int, 3> u_b_{}, theta_b_{};
  // the inputs as read, for check_inputs: load components and the slider
  const Component* slider_ = nullptr;
  double slider_sign_ = 1.0;
  std::vector<const Component*> loads_;
  Eigen::Vector3d f_b_ = Eigen::Vector3d::Zero(), t_b_ = Eigen::Vector3d::Zero();
  std::vector<std::string> names_;
  struct Column {
    int kind = 0, index = 0;  // what the column holds (Kind in the .cpp), index 0-based
  };
  std::vector<Column> columns_;
  std::string summary_;
};

/// A reference run: times and one row of values per time, columns named as in `flexframe run`.
struct ReferenceTable {
  std::vector<std::string> names;
  std::vector<double> t;
  std::vector<std::vector<double>> rows;
  /// The column called `name`. @throws std::out_of_range if there is none.
  std::vector<double> column(const std::string& name) const;
};

/// The reference at `times` (ModalReference, with its inputs checked at those times).
ReferenceTable modal_reference(const Model& model, const Dae& dae,
                               const std::vector<double>& times);

}  // namespace flexframe
