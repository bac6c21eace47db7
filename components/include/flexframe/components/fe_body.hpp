// flexframe/components/fe_body.hpp — a flexible body from FE data: mass and stiffness matrices in
// Matrix Market format, node coordinates, the dof map and the nodes of frame_a and frame_b,
// optionally reduced with the modal machinery of flexframe/components/modal.hpp
// (docs/fe-import.md).
//
// Files, in one folder:
//   mass.mtx, stiffness.mtx  the free-free matrices of every node (no boundary conditions, no
//                            constraints), Matrix Market coordinate real, symmetric (the lower
//                            triangle) or general; parsed line by line, each line checked
//   dofs.txt                 one line per matrix row, `node.direction` (CalculiX's .dof file):
//                            directions 1, 2, 3 translate along x, y, z; 4, 5, 6 rotate about them
//   nodes.txt                `id, x, y, z` per line [m] in frame_a's coordinates (CalculiX's *NODE
//                            lines); lines starting with `*` or `#` are skipped
//   frame_a.txt, frame_b.txt the node ids of each frame, separated by commas, spaces or lines
// frame_a's nodes are clamped to frame_a (the body's tangent frame: their dofs are removed).
// frame_b's nodes move rigidly with frame_b (a linear rigid interface: u_i = u_b + θ_b × (x_i −
// p_b), rotations θ_b), p_b the mean of their coordinates; q is the other nodes' dofs in file
// order, then frame_b's six (u_b, θ_b), as a DynBeam's.
//
// Invariants (flexframe/components/beam/invariants.hpp), from M and the coordinates:
//   - exact for any element: m_ff = Tᵀ·M·T and K = Tᵀ·K·T (T the clamp and interface map); m, Ū
//     and the inertia tensor from the rigid-body modes R (R_tᵀ·M·R_t, R_tᵀ·M·R_ω, R_ωᵀ·M·R_ω);
//     S̄ = R_tᵀ·M·T; the rotational coupling ∫ρ·ū0 × S = R_ωᵀ·M·T (so a rotary inertia such as a
//     beam's polar J_x is carried exactly in the antisymmetric part of ŪS; G_r = J_r = 0);
//   - for nodes with translations only (solid elements, isoparametric: one shape function per
//     node for all three directions, so M = m_ab ⊗ I₃, which is checked): also the symmetric
//     part of ŪS_kl = Σ_a x_a,k·(M row of dof (a, l)) and S̄_kl = m_ab at (a_k, b_l) — all exact;
//   - with rotational dofs (beam, shell nodes) those two come from the nodes' lumped masses
//     (HRZ: diagonal shares of M): they act only when frame_a rotates (centrifugal and Coriolis
//     terms of the deformation), where such a body is an approximation; with frame_a translating
//     or fixed it moves exactly as the element model.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/flexible_body.hpp"
#include "flexframe/components/modal.hpp"

namespace flexframe {

/// The FE data of a body, as read from its folder.
struct FeModel {
  SparseMatrixd M, K;  ///< free-free, n × n
  struct Dof {
    int node = 0;
    int direction = 0;  ///< 1..6
  };
  std::vector<Dof> dofs;              ///< per matrix row
  std::map<int, Vec3d> nodes;         ///< coordinates in frame_a [m]
  std::vector<int> frame_a, frame_b;  ///< node ids
};

/// Reads `folder` (the files of the header) under the rules of docs/fe-import.md ("What the
/// files may hold"): only regular files (a symlink is followed; a directory, FIFO or device is
/// refused, never waited on), lines of at most 1 MiB, node ids from 1 to 2147483647 each given
/// once, finite coordinates within ±1e6 m, finite matrix entries each given once, each matrix's
/// largest |entry| from 1e-50 to 1e50. The text files are read first, and each matrix's size
/// line is checked against dofs.txt's count and the file's length before anything of that size
/// is allocated. Errors name the file, the line and the value (escaped with printable()).
/// @throws ParameterError naming `owner`.
FeModel read_fe_model(const std::string& folder, const std::string& owner);

/// Writes `fe` to `folder` (created if needed) in the files of the header: the matrices as
/// symmetric Matrix Market with 17 significant digits, so that reading them back is exact.
/// Each file is written in place (a symlink is followed); a target that exists and is not a
/// regular file (a FIFO, a device, a directory) is refused before anything is written.
/// @throws WriteError naming the path and the reason.
void write_fe_model(const FeModel& fe, const std::string& folder);

/// The FlexibleData of the clamped and interfaced body, damping C = α1·m_ff + α2·K.
/// @throws ParameterError naming `owner` for inconsistent data (sizes, asymmetry, a dof map with
///   a direction outside 1..6, a node without coordinates or a dof given twice, coordinates that
///   are not finite or beyond ±1e6 m, matrix entries that are not finite or a scale outside
///   1e-50..1e50 (read_fe_model's rules, for models made by a program), unknown nodes,
///   a frame_a or frame_b set that is empty or shared, a stiffness without the rigid-body modes
///   of these coordinates, a clamped stiffness that is singular).
std::shared_ptr<const FlexibleData> fe_body_data(const FeModel& fe, const RayleighDamping& damping,
                                                 const std::string& owner);

/// What the data of an FE body are made of, for `flexframe fe` and `structure`: nodes, dofs,
/// which invariants are exact, mass, centre of mass.
std::string describe_fe_data(const FeModel& fe, const FlexibleData& data);

/// The free-free FE model of a DynBeam's elements (6 dofs per node, nodes on frame_a's x axis):
/// the beam's own consistent mass (with the polar inertia) and stiffness, frame_a at node 1,
/// frame_b at node nelm + 1. For the round trip through files.
/// @throws ParameterError for nelm outside 1..10000.
FeModel beam_fe_model(const BeamSpec& b);

/// A FlexibleBody from FE files, full or modal.
class FeBody : public FlexibleBody {
 public:
  struct Params {
    std::string folder;  ///< the files of the header
    RayleighDamping damping;
    /// 0 and f_max 0: every dof; otherwise as DynBeam's (modes n >= 1, kAutoModes with mode_tol)
    int modes = 0;
    double f_max = 0.0;
    double mode_tol = 1e-3;
    RootStart start;  ///< initial rigid state of frame_a, if the body is a root
  };
  FeBody(const std::string& name, const Params& p);
  /// From data in memory (a model read before, or made by a program).
  FeBody(const std::string& name, const FeModel& fe, const Params& p);
  const char* type() const override { return "FeBody"; }
  void describe(std::vector<std::string>& lines) const override;
  std::string large_rotation_remedy(int needed) const override;

  /// What the constructors derive from Params (fe_body.cpp).
  struct Built;

 private:
  FeBody(const std::string& name, Built built);
  std::vector<std::string> notes_;
};

}  // namespace flexframe
