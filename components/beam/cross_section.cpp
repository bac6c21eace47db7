#include "flexframe/components/beam/cross_section.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"

namespace flexframe {

namespace {
constexpr double kPi = 3.14159265358979323846;

void positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream s;
    s << "cross_section." << name << ": must be positive and finite (" << v << ")";
    throw ParameterError(s.str());
  }
}
}  // namespace

double st_venant_factor(double aspect) {
  static const double kRatio[] = {1.0, 1.25, 1.5, 2.0, 3.0, 4.0, 5.0, 10.0};
  static const double kF[] = {0.422, 0.515, 0.587, 0.686, 0.790, 0.843, 0.874, 0.937};
  if (!(aspect >= 1.0)) throw ParameterError("st_venant_factor: a/b must be >= 1");
  for (int i = 0; i + 1 < 8; ++i)
    if (aspect <= kRatio[i + 1]) {
      const double s = (aspect - kRatio[i]) / (kRatio[i + 1] - kRatio[i]);
      return kF[i] + s * (kF[i + 1] - kF[i]);
    }
  // beyond 10, linear in b/a between (b/a = 0.1, 0.937) and (b/a = 0, 1)
  return 1.0 - (1.0 - 0.937) * (10.0 / aspect);
}

CrossSection CrossSection::rectangle(double h, double w) {
  positive(h, "h");
  positive(w, "w");
  const double a = std::max(h, w), b = std::min(h, w);
  std::ostringstream d;
  d << "rectangle h = " << h << " m, w = " << w << " m";
  return {h * w, h * w * w * w / 12.0, w * h * h * h / 12.0,
          a * b * b * b / 3.0 * st_venant_factor(a / b), d.str()};
}

CrossSection CrossSection::square_pipe(double w_o, double t) {
  positive(w_o, "w_o");
  positive(t, "t");
  const double w_i = w_o - t;
  if (!(w_i > 0.0)) throw ParameterError("cross_section.t: must be smaller than w_o");
  const double I = (std::pow(w_o, 4) - std::pow(w_i, 4)) / 12.0;
  std::ostringstream d;
  d << "square pipe w_o = " << w_o << " m, t = " << t << " m";
  return {w_o * w_o - w_i * w_i, I, I, 0.422 * (std::pow(w_o, 4) - std::pow(w_i, 4)) / 3.0,
          d.str()};
}

CrossSection CrossSection::circle(double d) {
  positive(d, "d");
  std::ostringstream s;
  s << "circle d = " << d << " m";
  const double I = kPi * std::pow(d, 4) / 64.0;
  return {kPi * d * d / 4.0, I, I, 2.0 * I, s.str()};
}

CrossSection CrossSection::tube(double d_o, double t) {
  positive(d_o, "d_o");
  positive(t, "t");
  const double d_i = d_o - t;
  if (!(d_i > 0.0)) throw ParameterError("cross_section.t: must be smaller than d_o");
  const double I = kPi * (std::pow(d_o, 4) - std::pow(d_i, 4)) / 64.0;
  std::ostringstream s;
  s << "tube d_o = " << d_o << " m, t = " << t << " m";
  return {kPi * (d_o * d_o - d_i * d_i) / 4.0, I, I, 2.0 * I, s.str()};
}

CrossSection CrossSection::general(double A, double I_y, double I_z, double K_v) {
  positive(A, "A");
  positive(I_y, "I_y");
  positive(I_z, "I_z");
  positive(K_v, "K_v");
  return {A, I_y, I_z, K_v, "general section"};
}

}  // namespace flexframe
