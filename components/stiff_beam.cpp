#include "flexframe/components/stiff_beam.hpp"

#include <Eigen/SparseCholesky>
#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

std::shared_ptr<const FlexibleData> stiff_beam_data(const std::string& owner, const BeamSpec& b,
                                                    double alpha2) {
  if (!(alpha2 >= 0.0) || !std::isfinite(alpha2))
    throw ParameterError(owner + ".alpha2: must be finite and >= 0 (" + exact_text(alpha2) + ")");
  FlexibleInvariants full;
  try {
    full = beam_invariants(b);
  } catch (const ParameterError& e) {
    throw ParameterError(owner + "." + e.what());
  }
  const int n = full.n, ni = n - 6;  // interior dofs first, frame_b's six last
  // K* = K_bb − K_ibᵀ·K_ii⁻¹·K_ib. K_ii is banded (bandwidth 11) and positive definite (the
  // beam is clamped at frame_a): LDLᵀ in the natural order fills nothing outside the band, so
  // memory and time stay linear in nelm
  Eigen::MatrixXd Kc = full.K.bottomRightCorner(6, 6);
  Eigen::MatrixXd follow(ni, 6);
  if (ni > 0) {
    const SparseMatrixd Kii = full.K.topLeftCorner(ni, ni);
    const Eigen::MatrixXd Kib = full.K.topRightCorner(ni, 6);
    const Eigen::SimplicialLDLT<SparseMatrixd, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(Kii);
    if (ldlt.info() != Eigen::Success)
      throw ParameterError(owner + ".K: the interior stiffness is not positive definite (nelm " +
                           std::to_string(b.nelm) + "); check E, G and the section");
    follow = -ldlt.solve(Kib);  // the interior's static response to frame_b's dofs
    Kc -= Kib.transpose() * -follow;
  }
  Kc = 0.5 * (Kc + Kc.transpose());
  auto data = std::make_shared<FlexibleData>();
  FlexibleInvariants& inv = data->inv;
  inv.n = 6;
  inv.m = 0.0;  // massless
  for (auto& r : inv.US) r = Eigen::RowVectorXd::Zero(6);
  inv.Sbar = Eigen::MatrixXd::Zero(3, 6);
  for (auto& s : inv.Skl) s = SparseMatrixd(6, 6);
  inv.mff = SparseMatrixd(6, 6);
  inv.Gr = Eigen::MatrixXd::Zero(3, 6);
  inv.K = sparse_from_dense(Kc);
  data->C = sparse_from_dense(alpha2 * Kc);
  data->p0_b = Vec3d(b.L, 0.0, 0.0);
  data->u_b = {0, 1, 2};
  data->theta_b = {3, 4, 5};
  data->massless = true;
  // the nodes: the interior follows frame_b's six dofs statically, [follow; I]
  Eigen::MatrixXd to_full = Eigen::MatrixXd::Zero(n, 6);
  to_full.topRows(ni) = follow;
  to_full.bottomRows(6).setIdentity();
  data->nodes = beam_nodes(b);
  data->nodes.shape = data->nodes.shape * sparse_from_dense(to_full);
  data->prepare(owner);
  return data;
}

StiffBeam::StiffBeam(const std::string& name, const Params& p)
    : FlexibleBody(name,
                   FlexibleBody::Params{stiff_beam_data(name, p.beam, p.alpha2), 1, {}, {}, {}}) {}

std::string StiffBeam::large_rotation_remedy(int needed) const {
  return "connect a chain of at least " + std::to_string(needed) +
         " shorter StiffBeams (a StiffBeam has no segments)";
}

}  // namespace flexframe
