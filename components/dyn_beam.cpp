#include "flexframe/components/dyn_beam.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "flexframe/components/modal.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

RayleighDamping RayleighDamping::from_ratio(double zeta, double f1, double f2) {
  auto fail = [](const char* name, const char* rule, double v) {
    throw ParameterError(std::string("damping.") + name + ": " + rule + " (" + exact_text(v) + ")");
  };
  if (!(zeta >= 0.0) || !std::isfinite(zeta)) fail("zeta", "must be finite and >= 0", zeta);
  if (!(f1 > 0.0) || !std::isfinite(f1)) fail("f1", "must be positive and finite [Hz]", f1);
  if (!(f2 > f1) || !std::isfinite(f2)) fail("f2", "must be finite and greater than f1 [Hz]", f2);
  const double w1 = 2 * 3.14159265358979323846 * f1, w2 = 2 * 3.14159265358979323846 * f2;
  // ζ = α1/(2ω_i) + α2·ω_i/2, i = 1, 2
  RayleighDamping d;
  d.alpha1 = 2.0 * zeta * w1 * w2 / (w1 + w2);
  d.alpha2 = 2.0 * zeta / (w1 + w2);
  return d;
}

RayleighDamping RayleighDamping::material(double zeta, double f) {
  if (!(zeta >= 0.0) || !std::isfinite(zeta))
    throw ParameterError("damping.zeta: must be finite and >= 0 (" + exact_text(zeta) + ")");
  if (!(f > 0.0) || !std::isfinite(f))
    throw ParameterError("damping.f1: must be positive and finite [Hz] (" + exact_text(f) + ")");
  RayleighDamping d;
  d.alpha2 = zeta / (3.14159265358979323846 * f);  // ζ = α2·ω/2 at ω = 2π·f
  return d;
}

FlexibleData::Nodes beam_nodes(const BeamSpec& b) {
  // node 1 is clamped to frame_a; node k + 1 (k >= 1) has the dofs 6·(k − 1) .. 6·(k − 1) + 5
  FlexibleData::Nodes nodes;
  const int count = b.nelm + 1;
  for (int k = 0; k < count; ++k) nodes.x0.emplace_back(b.L * k / b.nelm, 0.0, 0.0);
  nodes.shape.resize(6 * count, 6 * b.nelm);
  std::vector<Eigen::Triplet<double>> ones;
  for (int i = 0; i < 6 * b.nelm; ++i) ones.emplace_back(6 + i, i, 1.0);
  nodes.shape.setFromTriplets(ones.begin(), ones.end());
  return nodes;
}

std::shared_ptr<const FlexibleData> beam_data(const std::string& owner, const BeamSpec& b,
                                              const RayleighDamping& damping,
                                              bool exact_torque_port, bool stiffening) {
  for (auto [name, v] : {std::pair{"alpha1", damping.alpha1}, {"alpha2", damping.alpha2}})
    if (!(v >= 0.0) || !std::isfinite(v))
      throw ParameterError(owner + ".damping." + name + ": must be finite and >= 0 (" +
                           exact_text(v) + ")");
  auto data = std::make_shared<FlexibleData>();
  try {
    data->inv = beam_invariants(b);
  } catch (const ParameterError& e) {
    throw ParameterError(owner + "." + e.what());
  }
  data->C = damping.alpha1 * data->inv.mff + damping.alpha2 * data->inv.K;  // sparse: union pattern
  if (stiffening) data->KG = beam_geometric_stiffness(b);
  data->p0_b = Vec3d(b.L, 0.0, 0.0);
  const int last = data->inv.n - 6;  // node nelm + 1: u, v, w, θx, θy, θz
  data->u_b = {last, last + 1, last + 2};
  data->theta_b = {last + 3, last + 4, last + 5};
  data->exact_torque_port = exact_torque_port;
  data->nodes = beam_nodes(b);
  data->prepare(owner);
  return data;
}

namespace {

/// One of `segments` equal parts of the beam (segments < 1 is refused by FlexibleBody).
BeamSpec segment_of(const BeamSpec& beam, int segments) {
  BeamSpec s = beam;
  s.L = beam.L / std::max(segments, 1);
  return s;
}

}  // namespace

struct DynBeam::Modal {
  FlexibleBody::Params body;
  Eigen::VectorXd frequencies;
  std::string choice;
  bool quasi_static = false;
};

std::vector<int> quasi_static_dofs(int nelm) {
  // node j + 2 = 2 .. nelm (the interior) has dofs 6·j + (u, v, w, θx, θy, θz)
  std::vector<int> condensed;
  for (int j = 0; j + 1 < nelm; ++j) {
    condensed.push_back(6 * j);      // axial u
    condensed.push_back(6 * j + 3);  // torsion θx
  }
  return condensed;
}

namespace {

/// The body's parameters: the segment's data, full or reduced to modes, and the start values
/// projected on the modes; with the normal modes' frequencies and how they were chosen.
DynBeam::Modal body_params(const std::string& name, const DynBeam::Params& p) {
  DynBeam::Modal out{{beam_data(name, segment_of(p.beam, p.segments), p.damping,
                                p.exact_torque_port, p.stiffening),
                      p.segments, p.q_start, p.qd_start, p.start},
                     {},
                     {}};
  FlexibleBody::Params& body = out.body;
  if (p.quasi_static && (p.modes != 0 || p.f_max != 0.0))
    throw ParameterError(
        name + ".quasi_static: applies to the full beam, not with modes or f_max " + "(modes " +
        std::to_string(p.modes) + ", f_max " + exact_text(p.f_max) +
        " Hz): the normal modes already leave the high axial and torsion modes out");
  if (p.modes == 0 && p.f_max == 0.0 && !p.quasi_static) return out;
  (void)mode_selection(p.modes, p.f_max, p.mode_tol, name);  // checks the choice first
  const FlexibleData& full = *body.data;
  const int n = full.inv.n, segments = std::max(p.segments, 1);
  auto check_start = [&](const Eigen::VectorXd& q, const char* what) {
    if (q.size() != 0 && q.size() != static_cast<Eigen::Index>(n) * segments)
      throw ParameterError(name + "." + what + ": needs " + std::to_string(n * segments) +
                           " values (6·nelm per segment), got " + std::to_string(q.size()));
  };
  check_start(p.q_start, "q_start");
  check_start(p.qd_start, "qd_start");
  if (p.quasi_static) {
    const std::vector<int> condensed = quasi_static_dofs(p.beam.nelm);
    const SparseMatrixd phi = static_condensation_basis(full, condensed, name);
    // a start keeps the retained dofs' values (the condensed ones then follow them); the
    // retained dofs in the basis's order: frame_b's six, then the others
    std::vector<int> kept(full.u_b.begin(), full.u_b.end());
    kept.insert(kept.end(), full.theta_b.begin(), full.theta_b.end());
    std::vector<bool> skip(n, false);
    for (int c : condensed) skip[c] = true;
    for (int k : kept) skip[k] = true;
    for (int j = 0; j < n; ++j)
      if (!skip[j]) kept.push_back(j);
    auto retained = [&](const Eigen::VectorXd& q) {
      if (q.size() == 0) return Eigen::VectorXd();
      const Eigen::Index nk = static_cast<Eigen::Index>(kept.size());
      Eigen::VectorXd eta(nk * segments);
      for (int j = 0; j < segments; ++j)
        for (Eigen::Index c = 0; c < nk; ++c) eta(j * nk + c) = q(j * n + kept[c]);
      return eta;
    };
    body.q_start = retained(p.q_start);
    body.qd_start = retained(p.qd_start);
    body.data = reduce_to_modes(full, phi, name);
    out.choice = "quasi-static axial and torsion: the interior's " +
                 std::to_string(condensed.size()) +
                 " axial and torsion dofs condensed onto frame_b's and the bending dofs";
    out.quasi_static = true;
    return out;
  }
  const ModeSelection selection = mode_selection(p.modes, p.f_max, p.mode_tol, name);
  const ModalBasis basis = craig_bampton_basis(full, selection, name);
  const int nm = static_cast<int>(basis.phi.cols());
  auto project = [&](const Eigen::VectorXd& q) {
    if (q.size() == 0) return Eigen::VectorXd();
    Eigen::VectorXd eta(static_cast<Eigen::Index>(nm) * segments);
    for (int j = 0; j < segments; ++j)
      eta.segment(static_cast<Eigen::Index>(j) * nm, nm) =
          modal_coordinates(full, basis, q.segment(static_cast<Eigen::Index>(j) * n, n));
    return eta;
  };
  body.q_start = project(p.q_start);
  body.qd_start = project(p.qd_start);
  body.data = reduce_to_modes(full, basis, name);
  out.frequencies = basis.frequencies;
  out.choice = modal_note(name, basis);
  if (selection.count != 0 && basis.frequencies.size() != selection.count)
    out.choice += "; one more keeps a pair of equal frequencies whole";
  return out;
}

}  // namespace

void DynBeam::describe(std::vector<std::string>& lines) const {
  if (choice_.empty()) return;
  lines.push_back(quasi_static_ ? name() + ": " + choice_ + ", " + std::to_string(data().inv.n) +
                                      " deformation coordinates"
                                : choice_);
}

DynBeam::DynBeam(const std::string& name, const Params& p)
    : DynBeam(name, p, body_params(name, p)) {}

DynBeam::DynBeam(const std::string& name, const Params& p, Modal body)
    : FlexibleBody(name, body.body),
      beam_(p.beam),
      frequencies_(std::move(body.frequencies)),
      choice_(std::move(body.choice)),
      quasi_static_(body.quasi_static) {}

std::vector<std::string> DynBeam::derived_output_names() const {
  std::vector<std::string> names = FlexibleBody::derived_output_names();
  names.insert(names.end(), {"shape.height", "shape.width"});
  return names;
}

void DynBeam::derived_outputs(const Eval<double>& x, double* out) const {
  FlexibleBody::derived_outputs(x, out);
  const std::size_t nodes = 9 * data().nodes.x0.size() * static_cast<std::size_t>(segments());
  const CrossSection& c = beam_.section;
  out[nodes] = std::sqrt(12.0 * c.I_z / c.A);
  out[nodes + 1] = std::sqrt(12.0 * c.I_y / c.A);
}

}  // namespace flexframe
