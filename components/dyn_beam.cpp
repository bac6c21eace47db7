#include "components/dyn_beam.hpp"

#include <algorithm>
#include <cmath>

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

DynBeam::DynBeam(const std::string& name, const Params& p)
    : FlexibleBody(name,
                   FlexibleBody::Params{beam_data(name, segment_of(p.beam, p.segments), p.damping,
                                                  p.exact_torque_port, p.stiffening),
                                        p.segments, p.q_start, p.qd_start, p.start}),
      beam_(p.beam) {}

}  // namespace flexframe
