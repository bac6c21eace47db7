#include "tests/support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace flexframe::test {

double Trajectory::operator()(const std::string& name, std::size_t k) const {
  return y.at(k)[dae->find(name)];
}

std::vector<double> Trajectory::series(const std::string& name) const {
  std::vector<double> s;
  for (std::size_t k = 0; k < t.size(); ++k) s.push_back((*this)(name, k));
  return s;
}

FrameState frame_state(const Trajectory& tr, const std::string& frame, std::size_t k) {
  FrameState s;
  for (int i = 0; i < 3; ++i) {
    const std::string j = "[" + std::to_string(i + 1) + "]";
    s.r(i) = tr(frame + ".r_0" + j, k);
    s.v(i) = tr(frame + ".v_0" + j, k);
    s.w(i) = tr(frame + ".w" + j, k);
    for (int c = 0; c < 3; ++c)
      s.T(i, c) =
          tr(frame + ".R.T[" + std::to_string(i + 1) + "," + std::to_string(c + 1) + "]", k);
  }
  return s;
}

Assembled assemble_named(const std::string& name, const Params& sets,
                         const AssembleOptions& options) {
  const ModelSpec& spec = find_model(name);
  auto model = build_model(spec, resolve_params(spec, sets));
  Dae dae = assemble(*model, spec.name, options);
  return {std::move(model), std::move(dae)};
}

Trajectory simulate_into_memory(const Dae& dae, const SolverOptions& o) {
  Trajectory tr;
  tr.dae = &dae;
  const int n = dae.full_size();  // outputs carry every unknown
  tr.stats = simulate(dae, o, [&](double t, const double* y, const double* yp) {
    tr.t.push_back(t);
    tr.y.emplace_back(y, y + n);
    tr.yp.emplace_back(yp, yp + n);
  });
  return tr;
}

std::vector<double> downward_zero_crossings(const std::vector<double>& t,
                                            const std::vector<double>& x,
                                            const std::vector<double>& xd) {
  std::vector<double> out;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    if (!(x[k] > 0.0 && x[k + 1] <= 0.0)) continue;
    const double h = t[k + 1] - t[k];
    auto hermite = [&](double s) {
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * x[k] + (s3 - 2 * s2 + s) * h * xd[k] +
             (-2 * s3 + 3 * s2) * x[k + 1] + (s3 - s2) * h * xd[k + 1];
    };
    double a = 0.0, b = 1.0;
    for (int i = 0; i < 80; ++i) {
      const double m = 0.5 * (a + b);
      (hermite(m) > 0.0 ? a : b) = m;
    }
    out.push_back(t[k] + 0.5 * (a + b) * h);
  }
  return out;
}

PerturbedState perturbed_state(const Dae& dae, unsigned seed, double spread,
                               double differential_spread) {
  if (differential_spread < 0.0) differential_spread = spread;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PerturbedState s{dae.start(), std::vector<double>(dae.size())};
  for (int i = 0; i < dae.size(); ++i) {
    s.y[i] += (dae.differential()[i] ? differential_spread : spread) * u(rng);
    s.yp[i] = u(rng);
  }
  return s;
}

namespace {
/// The DAE's iteration matrix ∂F/∂y + cj·∂F/∂y' (AD) and its central differences, dense.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> ad_and_fd_jacobians(const Dae& dae, double t, double cj,
                                                                const std::vector<double>& y,
                                                                const std::vector<double>& yp) {
  const int n = dae.size();
  auto ws = dae.make_workspace();
  std::vector<double> values(dae.nnz());
  dae.jacobian(t, cj, y.data(), yp.data(), values.data(), ws);
  Eigen::MatrixXd ad = Eigen::MatrixXd::Zero(n, n), fd(n, n);
  for (int c = 0; c < n; ++c)
    for (int p = dae.column_start()[c]; p < dae.column_start()[c + 1]; ++p)
      ad(dae.row_index()[p], c) = values[p];
  std::vector<double> yplus(y), ypplus(yp), yminus(y), ypminus(yp), rp(n), rm(n);
  for (int c = 0; c < n; ++c) {
    const double h = 1e-6 * (1.0 + std::abs(y[c]));
    const bool d = dae.differential()[c];
    yplus[c] += h;
    yminus[c] -= h;
    if (d) {
      ypplus[c] += cj * h;
      ypminus[c] -= cj * h;
    }
    dae.residual(t, yplus.data(), ypplus.data(), rp.data(), ws);
    dae.residual(t, yminus.data(), ypminus.data(), rm.data(), ws);
    for (int r = 0; r < n; ++r) fd(r, c) = (rp[r] - rm[r]) / (2 * h);
    yplus[c] = yminus[c] = y[c];
    ypplus[c] = ypminus[c] = yp[c];
  }
  return {ad, fd};
}
}  // namespace

double jacobian_mismatch(const Dae& dae, double t, double cj, const std::vector<double>& y,
                         const std::vector<double>& yp) {
  if (dae.size() == 0) return 0.0;  // nothing left to solve: no matrix
  const auto [ad, fd] = ad_and_fd_jacobians(dae, t, cj, y, yp);
  return ((ad - fd).cwiseAbs().array() / (1.0 + fd.cwiseAbs().array())).maxCoeff();
}

double row_scaled_jacobian_mismatch(const Dae& dae, double t, double cj,
                                    const std::vector<double>& y, const std::vector<double>& yp) {
  const auto [ad, fd] = ad_and_fd_jacobians(dae, t, cj, y, yp);
  double worst = 0.0;
  for (int r = 0; r < fd.rows(); ++r) {
    const double scale = std::max(1.0, fd.row(r).cwiseAbs().maxCoeff());
    worst = std::max(worst, (ad.row(r) - fd.row(r)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

void scale_entries(const std::string& path, double factor) {
  std::ifstream in(path);
  std::ostringstream out;
  std::string line;
  for (int k = 0; std::getline(in, line); ++k) {
    int i = 0, j = 0;
    double v = 0.0;
    char text[80];
    if (k >= 2 && std::sscanf(line.c_str(), "%d %d %lf", &i, &j, &v) == 3) {
      std::snprintf(text, sizeof text, "%d %d %.17g", i, j, v * factor);
      line = text;
    }
    out << line << "\n";
  }
  in.close();
  write_text(path, out.str());
}

}  // namespace flexframe::test
