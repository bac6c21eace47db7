#include "solver/newton.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/errors.hpp"
#include "solver/ida_solver.hpp"
#include "solver/sundials_handles.hpp"

namespace flexframe {
namespace detail {

std::string largest(const std::vector<std::string>& names, const std::vector<double>& v,
                    int count) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  count = std::min<int>(count, static_cast<int>(v.size()));
  std::partial_sort(order.begin(), order.begin() + count, order.end(),
                    [&](int a, int b) { return std::abs(v[a]) > std::abs(v[b]); });
  std::ostringstream s;
  for (int k = 0; k < count; ++k)
    s << (k ? ", " : "") << names[order[k]] << " (" << v[order[k]] << ")";
  return s.str();
}

namespace {
double max_norm(const std::vector<double>& v) {
  double m = 0.0;
  for (double e : v) m = std::isnan(e) ? INFINITY : std::max(m, std::abs(e));
  return m;
}
}  // namespace

struct KluNewton::Impl {
  const Dae& dae;
  Context ctx = make_context();
  Vector x, b;
  Matrix J;
  LinearSolver ls;
  std::vector<double> r, trial, r_trial;
  explicit Impl(const Dae& d) : dae(d) {
    const int n = dae.size();
    x.reset(N_VNew_Serial(n, ctx.get()));
    b.reset(N_VNew_Serial(n, ctx.get()));
    J.reset(SUNSparseMatrix(n, n, dae.nnz(), CSC_MAT, ctx.get()));
    ls.reset(SUNLinSol_KLU(x.get(), J.get(), ctx.get()));
    if (!J || !ls || SUNLinSolInitialize(ls.get()) != 0)
      throw SolverError("could not create the KLU solver");
    r.resize(n);
    trial.resize(n);
    r_trial.resize(n);
  }
};

KluNewton::KluNewton(const Dae& dae) : impl_(std::make_unique<Impl>(dae)) {}
KluNewton::~KluNewton() = default;

NewtonOutcome KluNewton::solve(const NewtonSystem& g, std::vector<double>& u, double tol,
                               int max_iterations) {
  Impl& m = *impl_;
  const int n = m.dae.size();
  g.residual(u, m.r);
  const double scale = std::max(1.0, max_norm(m.r));
  NewtonOutcome out;
  for (;; ++out.iterations) {
    out.residual_norm = max_norm(m.r);
    if (out.residual_norm <= tol * scale) {
      out.converged = true;
      return out;
    }
    if (out.iterations == max_iterations) break;
    load_pattern(m.dae, m.J.get());
    g.jacobian(u, SM_DATA_S(m.J.get()));
    if (SUNLinSolSetup(m.ls.get(), m.J.get()) != 0) {
      out.failure =
          "the Jacobian is singular at Newton iteration " + std::to_string(out.iterations);
      return out;
    }
    for (int i = 0; i < n; ++i) NV_Ith_S(m.b.get(), i) = -m.r[i];
    if (SUNLinSolSolve(m.ls.get(), m.J.get(), m.x.get(), m.b.get(), 0.0) != 0) {
      out.failure = "the KLU solve failed";
      return out;
    }
    double step = 1.0;
    for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
      for (int i = 0; i < n; ++i) m.trial[i] = u[i] + step * NV_Ith_S(m.x.get(), i);
      g.residual(m.trial, m.r_trial);
      if (max_norm(m.r_trial) < out.residual_norm) break;
    }
    u.swap(m.trial);
    m.r.swap(m.r_trial);
  }
  out.failure = "Newton did not converge in " + std::to_string(max_iterations) + " iterations";
  return out;
}

void consistent_initial_values(const Dae& dae, double t, std::vector<double>& y,
                               std::vector<double>& yp) {
  const int n = dae.size();
  const auto& diff = dae.differential();
  auto ws = dae.make_workspace();
  KluNewton newton(dae);
  std::vector<double> yy(n), yyp(n), j1(dae.nnz());
  // unknowns u: y_j for algebraic j, y'_j for differential j; the differential y stay as given
  auto solve_at = [&](double time, const std::vector<double>& y_diff, std::vector<double>& u) {
    auto split = [&](const std::vector<double>& uu) {
      for (int i = 0; i < n; ++i) {
        yy[i] = diff[i] ? y_diff[i] : uu[i];
        yyp[i] = diff[i] ? uu[i] : 0.0;
      }
    };
    NewtonSystem g;
    g.residual = [&](const std::vector<double>& uu, std::vector<double>& r) {
      split(uu);
      dae.residual(time, yy.data(), yyp.data(), r.data(), ws);
    };
    g.jacobian = [&](const std::vector<double>& uu, double* values) {
      split(uu);
      // column j: dF/dy_j (algebraic) or dF/dy'_j = J(cj = 1) − J(cj = 0) (differential)
      dae.jacobian(time, 0.0, yy.data(), yyp.data(), values, ws);
      dae.jacobian(time, 1.0, yy.data(), yyp.data(), j1.data(), ws);
      for (int c = 0; c < n; ++c)
        if (diff[c])
          for (int p = dae.column_start()[c]; p < dae.column_start()[c + 1]; ++p)
            values[p] = j1[p] - values[p];
    };
    const NewtonOutcome out = newton.solve(g, u, 1e-13, 60);
    if (!out.converged) {
      std::vector<double> r(n);
      g.residual(u, r);
      throw SolverError("consistent initial values at t = " + std::to_string(time) +
                        " s not found: " + out.failure +
                        "; largest residuals: " + largest(dae.equation_names(), r, 5));
    }
  };
  std::vector<double> u(n);
  for (int i = 0; i < n; ++i) u[i] = diff[i] ? yp[i] : y[i];
  solve_at(t, y, u);
  for (int i = 0; i < n; ++i) (diff[i] ? yp[i] : y[i]) = u[i];

  // algebraic y' by a forward difference over δ, the differential y advanced by δ·y'
  const double delta = 1e-7 * std::max(1.0, std::abs(t));
  std::vector<double> y_ahead(n), u_ahead = u;
  for (int i = 0; i < n; ++i) y_ahead[i] = diff[i] ? y[i] + delta * yp[i] : y[i];
  solve_at(t + delta, y_ahead, u_ahead);
  for (int i = 0; i < n; ++i)
    if (!diff[i]) yp[i] = (u_ahead[i] - u[i]) / delta;
}

}  // namespace detail

StaticResult solve_static(const Dae& dae, const StaticOptions& o, std::vector<double> y_guess) {
  const int n = dae.size();
  if (!(o.pseudo_step > 0.0))
    throw ParameterError("static.pseudo_step: must be positive (" + std::to_string(o.pseudo_step) +
                         ")");
  StaticResult result;
  result.y = y_guess.empty() ? dae.start() : std::move(y_guess);
  if (static_cast<int>(result.y.size()) != n)
    throw ParameterError("static.y_guess: size must equal the number of unknowns (" +
                         std::to_string(result.y.size()) + ")");
  {  // start from kinematics consistent with the guessed coordinates
    std::vector<double> yp(n, 0.0);
    try {
      detail::consistent_initial_values(dae, o.time, result.y, yp);
    } catch (const SolverError&) {
      // no consistent start; the continuation below starts from the guess as it is
    }
  }
  auto ws = dae.make_workspace();
  const auto& diff = dae.differential();
  detail::KluNewton newton(dae);
  std::vector<double> y_prev(n), yp(n, 0.0), r(n);
  double cj = 0.0;  // 1/Δτ
  detail::NewtonSystem g;
  // pseudo-time step: F(t, y, (y − y_prev)/Δτ) = 0, backward Euler on the model's own dynamics
  g.residual = [&](const std::vector<double>& y, std::vector<double>& res) {
    for (int i = 0; i < n; ++i) yp[i] = diff[i] ? cj * (y[i] - y_prev[i]) : 0.0;
    dae.residual(o.time, y.data(), yp.data(), res.data(), ws);
  };
  g.jacobian = [&](const std::vector<double>& y, double* values) {
    for (int i = 0; i < n; ++i) yp[i] = diff[i] ? cj * (y[i] - y_prev[i]) : 0.0;
    dae.jacobian(o.time, cj, y.data(), yp.data(), values, ws);
  };
  auto static_norm = [&](const std::vector<double>& y) {
    const std::vector<double> zero(n, 0.0);
    dae.residual(o.time, y.data(), zero.data(), r.data(), ws);
    double m = 0.0;
    for (double e : r) m = std::isnan(e) ? INFINITY : std::max(m, std::abs(e));
    return m;
  };
  const double scale = std::max(1.0, static_norm(result.y));
  double norm = static_norm(result.y), dtau = o.pseudo_step;
  for (result.pseudo_steps = 0; result.pseudo_steps < o.max_iterations; ++result.pseudo_steps) {
    if (norm <= o.tol * scale) break;
    // Newton on F(t, y, 0) once Δτ is effectively infinite, else one pseudo-time step
    cj = dtau > 1e12 ? 0.0 : 1.0 / dtau;
    y_prev = result.y;
    std::vector<double> y = result.y;
    const detail::NewtonOutcome step = newton.solve(g, y, cj == 0.0 ? o.tol : 1e-10, 12);
    result.newton_iterations += step.iterations;
    const double new_norm = step.converged ? static_norm(y) : INFINITY;
    if (!step.converged || !std::isfinite(new_norm)) {
      if (cj == 0.0) dtau = 1e6;  // the last Newton failed: go back to continuation
      dtau *= 0.25;
      if (dtau < 1e-12 * o.pseudo_step) break;
      continue;
    }
    result.y.swap(y);
    // switched evolution relaxation, with a floor: Δτ grows at least geometrically, so that the
    // backward-Euler damping of the pseudo-motion becomes strong even where the residual oscillates
    dtau *= std::clamp(norm / std::max(new_norm, 1e-300), 1.5, 10.0);
    norm = new_norm;
  }
  result.residual_norm = norm;
  if (norm <= o.tol * scale) return result;
  static_norm(result.y);
  std::ostringstream s;
  s << "static solve did not converge in " << o.max_iterations
    << " pseudo-time steps (a free body or an unrestrained joint has no equilibrium); largest "
       "residuals: "
    << detail::largest(dae.equation_names(), r, 5);
  throw SolverError(s.str());
}

}  // namespace flexframe
