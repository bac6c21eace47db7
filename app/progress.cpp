#include "app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "flexframe/components/flexible_body.hpp"

namespace flexframe::cli {

namespace {

/// "0.42 s", "1 min 5 s", "2 h 3 min": what a person reads at a glance.
std::string duration_text(double s) {
  char buf[48];
  if (s < 60.0)
    std::snprintf(buf, sizeof buf, "%.*f s", s < 10.0 ? 1 : 0, s);
  else if (s < 3600.0)
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s / 60.0),
                  static_cast<int>(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s / 3600.0),
                  static_cast<int>(s / 60.0) % 60);
  return buf;
}

}  // namespace

ProgressLine::ProgressLine(double t_start, double t_end, bool enabled)
    : t_start_(t_start),
      t_end_(t_end),
      enabled_(enabled && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressLine::~ProgressLine() {
  finish();
}

void ProgressLine::update(double t, long steps) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - start_).count();
  if (wall < 1.0 || (shown_ && now - last_ < std::chrono::milliseconds(250))) return;
  last_ = now;
  const double done = std::clamp((t - t_start_) / (t_end_ - t_start_), 0.0, 1.0);
  const std::string eta = done > 0.0 ? duration_text(wall * (1.0 - done) / done) : "?";
  // \r and erase-to-end-of-line: the line is rewritten in place
  std::fprintf(stderr, "\r\033[Kt = %.6g s of %.6g s (%.1f %%), %ld steps, %s, ETA %s", t, t_end_,
               100.0 * done, steps, duration_text(wall).c_str(), eta.c_str());
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::finish() {
  if (!shown_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  shown_ = false;
}

std::string undamped_warning(const Model& model, const ModelSpec& spec, Method method) {
  if (method == Method::genalpha) return "";
  std::string names;
  int count = 0;
  for (const auto& c : model.components()) {
    const auto* body = dynamic_cast<const FlexibleBody*>(c.get());
    if (!body || body->massless()) continue;
    const SparseMatrixd& C = body->data().C;
    if (C.nonZeros() > 0 && C.norm() > 0.0) continue;
    names += (count++ ? ", " : "") + body->name();
  }
  if (count == 0) return "";
  auto has = [&](const char* p) {
    return std::any_of(spec.params.begin(), spec.params.end(),
                       [&](const ParamSpec& s) { return s.name == p; });
  };
  std::string remedies;
  auto add = [&](const std::string& r) { remedies += (remedies.empty() ? "" : "; ") + r; };
  // the remedies that reach the highest modes (measured on FreeBeam, 0.05 s: 14416 steps
  // undamped, 1672 with zeta = 0.01, 500 with genalpha; fewer modes or quasi_static keep the
  // stiff static modes and save little)
  if (has("zeta"))
    add("damping, e.g. --set zeta=0.01");
  else if (has("alpha2"))
    add("stiffness-proportional damping, e.g. --set alpha2=1e-5");
  else
    add("damping (DynBeam::Params::damping, e.g. RayleighDamping::material(0.01, f))");
  add("--method genalpha --dt …, whose rho_inf < 1 damps the highest modes numerically");
  const std::string why = method == Method::rk4
                              ? "RK4's stable step is set by them, so the run will be slow"
                              : "BDF (IDA) must follow them with tiny steps, so the run will be "
                                "slow";
  return names + (count == 1 ? " has" : " have") +
         " no damping: the highest modes of an undamped beam (its axial and torsion modes, "
         "kHz and more) are never damped, and " +
         why + ". Remedies: " + remedies;
}

}  // namespace flexframe::cli
