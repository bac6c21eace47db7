#include "components/dyn_beam.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace flexframe {

RayleighDamping RayleighDamping::from_ratio(double zeta, double f1, double f2) {
  if (!(zeta >= 0.0) || !(f1 > 0.0) || !(f2 > f1)) {
    std::ostringstream s;
    s << "damping: needs zeta >= 0 and 0 < f1 < f2 (zeta " << zeta << ", f1 " << f1 << " Hz, f2 "
      << f2 << " Hz)";
    throw ParameterError(s.str());
  }
  const double w1 = 2 * 3.14159265358979323846 * f1, w2 = 2 * 3.14159265358979323846 * f2;
  // ζ = α1/(2ω_i) + α2·ω_i/2, i = 1, 2
  RayleighDamping d;
  d.alpha1 = 2.0 * zeta * w1 * w2 / (w1 + w2);
  d.alpha2 = 2.0 * zeta / (w1 + w2);
  return d;
}

std::shared_ptr<const FlexibleData> beam_data(const std::string& owner, const BeamSpec& b,
                                              const RayleighDamping& damping) {
  if (!(damping.alpha1 >= 0.0) || !(damping.alpha2 >= 0.0))
    throw ParameterError(owner + ".damping: alpha1 and alpha2 must not be negative (" +
                         std::to_string(damping.alpha1) + ", " + std::to_string(damping.alpha2) +
                         ")");
  auto data = std::make_shared<FlexibleData>();
  try {
    data->inv = beam_invariants(b);
  } catch (const ParameterError& e) {
    throw ParameterError(owner + "." + e.what());
  }
  data->C = damping.alpha1 * data->inv.mff + damping.alpha2 * data->inv.K;  // sparse: union pattern
  data->p0_b = Vec3d(b.L, 0.0, 0.0);
  const int last = data->inv.n - 6;  // node nelm + 1: u, v, w, θx, θy, θz
  data->u_b = {last, last + 1, last + 2};
  data->theta_b = {last + 3, last + 4, last + 5};
  data->prepare(owner);
  return data;
}

DynBeam::DynBeam(const std::string& name, const Params& p)
    : FlexibleBody(name, FlexibleBody::Params{beam_data(name, p.beam, p.damping), p.q_start,
                                              p.qd_start, p.start}),
      beam_(p.beam) {}

}  // namespace flexframe
