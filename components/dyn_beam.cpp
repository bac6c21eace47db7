#include "components/dyn_beam.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "components/modal.hpp"
#include "core/errors.hpp"
#include "core/text.hpp"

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

namespace {

/// The body's parameters: the segment's data, full or reduced to modes, and the start values
/// projected on the modes; with the normal modes' frequencies.
std::pair<FlexibleBody::Params, Eigen::VectorXd> body_params(const std::string& name,
                                                             const DynBeam::Params& p) {
  FlexibleBody::Params body{
      beam_data(name, segment_of(p.beam, p.segments), p.damping, p.exact_torque_port, p.stiffening),
      p.segments, p.q_start, p.qd_start, p.start};
  if (p.modes == 0) return {body, Eigen::VectorXd()};
  if (p.modes < 0)
    throw ParameterError(name + ".modes: must be 0 (the full beam) or at least 1, got " +
                         std::to_string(p.modes));
  const FlexibleData& full = *body.data;
  const ModalBasis basis = craig_bampton_basis(full, p.modes, name);
  const int n = full.inv.n, segments = std::max(p.segments, 1);
  const int nm = static_cast<int>(basis.phi.cols());
  auto project = [&](const Eigen::VectorXd& q, const char* what) {
    if (q.size() == 0) return Eigen::VectorXd();
    if (q.size() != static_cast<Eigen::Index>(n) * segments)
      throw ParameterError(name + "." + what + ": needs " + std::to_string(n * segments) +
                           " values (6·nelm per segment), got " + std::to_string(q.size()));
    Eigen::VectorXd eta(static_cast<Eigen::Index>(nm) * segments);
    for (int j = 0; j < segments; ++j)
      eta.segment(static_cast<Eigen::Index>(j) * nm, nm) =
          modal_coordinates(full, basis, q.segment(static_cast<Eigen::Index>(j) * n, n));
    return eta;
  };
  body.q_start = project(p.q_start, "q_start");
  body.qd_start = project(p.qd_start, "qd_start");
  body.data = reduce_to_modes(full, basis, name);
  return {body, basis.frequencies};
}

}  // namespace

void DynBeam::describe(std::vector<std::string>& lines) const {
  if (frequencies_.size() == 0) return;
  std::ostringstream s;
  s << name() << ": modal, 6 static modes of frame_b + " << frequencies_.size()
    << " normal modes with frame_b held (";
  for (Eigen::Index m = 0; m < frequencies_.size(); ++m)
    s << (m ? ", " : "") << std::setprecision(4) << frequencies_(m);
  s << " Hz)";
  if (frequencies_.size() != modes_asked_)
    s << "; " << modes_asked_ << " asked, one more keeps a pair of equal frequencies whole";
  lines.push_back(s.str());
}

DynBeam::DynBeam(const std::string& name, const Params& p)
    : DynBeam(name, p, body_params(name, p)) {}

DynBeam::DynBeam(const std::string& name, const Params& p,
                 std::pair<FlexibleBody::Params, Eigen::VectorXd> body)
    : FlexibleBody(name, body.first),
      beam_(p.beam),
      frequencies_(std::move(body.second)),
      modes_asked_(p.modes) {}

}  // namespace flexframe
