// models/bare_ode.hpp — the bare linear ODE of a clamped-beam scene, M·q̈ + C·q̇ + K·q = F, in
// first-order form, from the scene's own matrices: the baseline that `flexframe bench overhead`
// measures the acausal model against (same solver, tolerances and output grid).
//
// It is what a hand-written beam code would integrate: the beam's m_ff, C and K and the
// generalised step load F that the modal reference (models/modal_reference.hpp) reads from the
// model, and nothing else — no frames, no node kinematics, no flows. For a scene whose model is
// linear (the thesis's torque port, frame_a clamped), its q history is the model's.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flexframe/components/beam/invariants.hpp"
#include "flexframe/core/component.hpp"
#include "flexframe/core/dae.hpp"
#include "flexframe/core/model.hpp"

namespace flexframe {

/// der(q) = qd, M·der(qd) + C·qd + K·q = F. Variables q[1..N], qd[1..N] (differential, from rest);
/// no frames.
class BareLinearOde : public ComponentBase<BareLinearOde> {
 public:
  struct Params {
    SparseMatrixd M, C, K;  ///< N × N; C may be empty (no damping)
    Eigen::VectorXd F;      ///< constant generalised load
  };
  BareLinearOde(const std::string& name, Params p);
  const char* type() const override { return "BareLinearOde"; }

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const;
  /// q, q̇, q̈ and the residual of motion: 4·N scalars.
  ScratchSize scratch_size() const override;

 private:
  void declare(Declaration& d) override;
  Params p_;
  Var q_, qd_;
  Eqs der_q_, motion_;
};

/// The bare ODE of a scene the modal reference accepts with step loads only (no base motion):
/// the beam's m_ff, C and K and its generalised step load, in a model of its own, with the
/// component named like the beam so that its q columns have the beam's names.
/// @throws ModelError for a scene the modal reference refuses, or one with a base motion.
std::unique_ptr<Model> bare_linear_ode(const Model& model, const Dae& dae);

}  // namespace flexframe
