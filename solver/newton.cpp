#include "newton.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "klu.hpp"
#include "sundials_handles.hpp"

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
/// Newton has converged when its full step changes no unknown by more than this, relative to
/// max(|u|, 1): about 100 ulps, the level at which rounding in the residual moves the solution.
constexpr double kStepTolerance = 2e-14;

double max_norm(const std::vector<double>& v) {
  double m = 0.0;
  for (double e : v) m = std::isnan(e) ? INFINITY : std::max(m, std::abs(e));
  return m;
}
}  // namespace

struct KluNewton::Impl {
  const Dae& dae;
  bool factored = false;
  Context ctx = make_context();
  Vector x, b;
  Matrix J;
  LinearSolver ls;
  std::vector<double> r, trial, r_trial, row_scale;
  /// Backward error's row sizes: each residual against the size of the terms it is made of,
  /// estimated as Σ_j |∂G_i/∂u_j|·(|u_j| + 1) from J's values, plus the held variables' terms.
  /// At ~1e-13 the residual is rounding noise, whatever its unit.
  void size_rows(const NewtonSystem& g, const std::vector<double>& u) {
    const int n = dae.size();
    std::fill(row_scale.begin(), row_scale.end(), 0.0);
    const double* values = SM_DATA_S(J.get());
    for (int c = 0; c < n; ++c)
      for (int p = dae.column_start()[c]; p < dae.column_start()[c + 1]; ++p)
        row_scale[dae.row_index()[p]] += std::abs(values[p]) * (std::abs(u[c]) + 1.0);
    if (g.fixed_terms)
      for (int i = 0; i < n; ++i) row_scale[i] += (*g.fixed_terms)[i];
  }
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
    row_scale.resize(n);
  }
};

KluNewton::KluNewton(const Dae& dae) : impl_(std::make_unique<Impl>(dae)) {}
KluNewton::~KluNewton() = default;

NewtonOutcome KluNewton::solve(const NewtonSystem& g, std::vector<double>& u, double tol,
                               int max_iterations) {
  Impl& m = *impl_;
  const int n = m.dae.size();
  g.residual(u, m.r);
  NewtonOutcome out;
  for (;; ++out.iterations) {
    out.residual_norm = max_norm(m.r);
    if (out.residual_norm == 0.0) {
      out.converged = true;
      return out;
    }
    if (out.iterations == max_iterations) break;
    load_pattern(m.dae, m.J.get());
    g.jacobian(u, SM_DATA_S(m.J.get()));
    // KLU refactors with the pivots of its first factorisation (SUNDIALS' setup, with its rcond
    // check); when the matrix has changed in kind (cj → 0 at the end of a continuation) they may
    // not do: factor afresh, with pivoting, before giving up. A fresh factorisation (the first
    // one too) keeps the symbolic analysis, which depends on the pattern only (solver/klu.hpp).
    m.factored = false;
    if ((SUNLinSol_KLUGetNumeric(m.ls.get()) == nullptr ||
         SUNLinSolSetup(m.ls.get(), m.J.get()) != 0) &&
        klu_factor_afresh(m.ls.get(), m.J.get()) != 0) {
      const auto singular = SUNLinSol_KLUGetCommon(m.ls.get())->singular_col;
      out.singular_column = (singular >= 0 && singular < n) ? static_cast<int>(singular) : -1;
      out.failure =
          "the Jacobian is singular at Newton iteration " + std::to_string(out.iterations);
      return out;
    }
    m.factored = true;
    m.size_rows(g, u);
    double backward = 0.0;
    for (int i = 0; i < n; ++i)
      backward = std::max(backward, std::abs(m.r[i]) / std::max(m.row_scale[i], 1e-300));
    if (backward <= tol) {
      out.converged = true;
      return out;
    }
    for (int i = 0; i < n; ++i) NV_Ith_S(m.b.get(), i) = -m.r[i];
    if (SUNLinSolSolve(m.ls.get(), m.J.get(), m.x.get(), m.b.get(), 0.0) != 0) {
      out.failure = "the KLU solve failed";
      return out;
    }
    // A full step at the rounding level of u: converged, whatever the residual's units are
    // (forces of 1e4 N leave residuals of 1e-12 that no absolute target would accept).
    double step_size = 0.0;
    for (int i = 0; i < n; ++i)
      step_size = std::max(step_size, std::abs(NV_Ith_S(m.x.get(), i)) / (std::abs(u[i]) + 1.0));
    // line search on the residuals scaled by their row sizes, so that equations in N and in rad
    // weigh alike
    auto merit = [&](const std::vector<double>& r) {
      double worst = 0.0;
      for (int i = 0; i < n; ++i) {
        const double e = std::abs(r[i]) / std::max(m.row_scale[i], 1e-300);
        worst = std::isnan(e) ? INFINITY : std::max(worst, e);
      }
      return worst;
    };
    double step = 1.0;
    bool descended = false;
    for (int halving = 0; halving < 30 && !descended; ++halving, step *= 0.5) {
      for (int i = 0; i < n; ++i) m.trial[i] = u[i] + step * NV_Ith_S(m.x.get(), i);
      g.residual(m.trial, m.r_trial);
      descended = merit(m.r_trial) < backward;
      if (!descended && halving == 0 && step_size <= kStepTolerance) break;
    }
    if (step_size <= kStepTolerance) {  // take the full step and stop
      for (int i = 0; i < n; ++i) u[i] += NV_Ith_S(m.x.get(), i);
      g.residual(u, m.r);
      out.residual_norm = max_norm(m.r);
      out.converged = true;
      ++out.iterations;
      return out;
    }
    if (!descended) {
      // no step lowers the residual: at the rounding floor that is convergence, else failure
      if (backward <= 1e3 * tol) {
        out.converged = true;
        return out;
      }
      std::ostringstream f;
      f << "the line search found no descent at Newton iteration " << out.iterations
        << " (backward error " << backward << ", Newton step " << step_size << ")";
      out.failure = f.str();
      return out;
    }
    u.swap(m.trial);
    m.r.swap(m.r_trial);
  }
  out.failure = "Newton did not converge in " + std::to_string(max_iterations) + " iterations";
  return out;
}

SimplifiedOutcome KluNewton::solve_simplified(const NewtonSystem& g, std::vector<double>& u,
                                              double tol, double floor_limit, int max_iterations) {
  Impl& m = *impl_;
  SimplifiedOutcome out;
  if (!m.factored) return out;
  const int n = m.dae.size();
  // The row sizes from the factorised Jacobian's values and today's u: those of the last full
  // solve are stale, and an acceleration row whose terms have grown since (a tip transient)
  // would show its rounding as a backward error far above the target.
  m.size_rows(g, u);
  auto backward = [&]() {
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e = std::abs(m.r[i]) / std::max(m.row_scale[i], 1e-300);
      worst = std::isnan(e) ? INFINITY : std::max(worst, e);
    }
    return worst;
  };
  g.residual(u, m.r);
  double previous = INFINITY;
  for (int it = 0; it < max_iterations; ++it) {
    const double e = backward();
    if (e <= tol) {
      out.converged = true;
      return out;
    }
    // No longer halving: at the rounding floor that is convergence (up to floor_limit), else
    // the old factorisation is too far off. The floor of a stiff beam's acceleration rows can
    // lie above tol: rounding in K·q over a small modal mass moves q̈, and the kinematic rows
    // downstream (frame_b's z) show it, however good the factorisation.
    if (!(e < 0.5 * previous)) {
      out.converged = e <= floor_limit;
      out.stalled_at = e;
      return out;
    }
    previous = e;
    for (int i = 0; i < n; ++i) NV_Ith_S(m.b.get(), i) = -m.r[i];
    if (SUNLinSolSolve(m.ls.get(), m.J.get(), m.x.get(), m.b.get(), 0.0) != 0) return out;
    for (int i = 0; i < n; ++i) u[i] += NV_Ith_S(m.x.get(), i);
    g.residual(u, m.r);
  }
  out.converged = backward() <= tol;
  return out;
}

AlgebraicSolve::AlgebraicSolve(const Dae& dae)
    : dae_(dae),
      newton_(dae),
      ws_(dae.make_workspace()),
      y_(dae.size()),
      yp_(dae.size()),
      j1_(dae.nnz()),
      jy_(dae.nnz(), 0.0),
      fixed_(dae.size()) {}

void AlgebraicSolve::solve(double time, const std::vector<double>& y_diff, std::vector<double>& u,
                           bool reuse) {
  const int n = dae_.size();
  const auto& diff = dae_.differential();
  auto split = [&](const std::vector<double>& uu) {
    for (int i = 0; i < n; ++i) {
      y_[i] = diff[i] ? y_diff[i] : uu[i];
      yp_[i] = diff[i] ? uu[i] : 0.0;
    }
  };
  NewtonSystem g;
  g.residual = [&](const std::vector<double>& uu, std::vector<double>& r) {
    split(uu);
    ++residual_evals_;
    dae_.residual(time, y_.data(), yp_.data(), r.data(), ws_);
  };
  g.jacobian = [&](const std::vector<double>& uu, double* values) {
    split(uu);
    ++jacobian_evals_;
    // column j: dF/dy_j (algebraic) or dF/dy'_j = J(cj = 1) − J(cj = 0) (differential)
    dae_.jacobian(time, 0.0, y_.data(), yp_.data(), values, ws_);
    dae_.jacobian(time, 1.0, y_.data(), yp_.data(), j1_.data(), ws_);
    for (int c = 0; c < n; ++c)
      if (diff[c])
        for (int p = dae_.column_start()[c]; p < dae_.column_start()[c + 1]; ++p) {
          jy_[p] = values[p];
          values[p] = j1_[p] - values[p];
        }
    fixed_terms(y_diff);
  };
  g.fixed_terms = &fixed_;
  fixed_terms(y_diff);  // for the simplified iterations: today's states, the last ∂F/∂y
  u0_ = u;
  // A stall at a rounding floor within 10·tol_ is accepted, and the target is raised to twice
  // the floor the last solves stalled at (decaying, at most 10·tol_): iterating down to a floor
  // costs a residual per output and proves nothing. Above 10·tol_ a fresh Newton matrix is
  // taken: at 100·tol_ the spin-up's two views of one tip (tests/models/spin_up_test.cpp) came
  // 2e-6 m apart, 20 times the 1e-3·rtol the projection promises.
  floor_ *= 0.9;
  const double target = std::min(std::max(tol_, 2.0 * floor_), 10.0 * tol_);
  if (reuse) {
    const SimplifiedOutcome s = newton_.solve_simplified(g, u, target, 10.0 * tol_, 6);
    if (s.converged) {
      floor_ = std::max(floor_, s.stalled_at);
      return;
    }
  }
  u = u0_;
  const NewtonOutcome out = newton_.solve(g, u, 0.1 * tol_, 60);
  if (!out.converged) {
    std::vector<double> r(n);
    g.residual(u, r);
    std::ostringstream s;
    s << "consistent values at t = " << time << " s not found: " << out.failure;
    if (out.singular_column >= 0)
      s << " (" << (diff[out.singular_column] ? "der(" : "")
        << dae_.variable_names()[out.singular_column] << (diff[out.singular_column] ? ")" : "")
        << " is not determined: is there inertia on that joint or body?)";
    s << "; largest residuals: " << largest(dae_.equation_names(), r, 5);
    throw SolverError(s.str());
  }
}

void AlgebraicSolve::fixed_terms(const std::vector<double>& y_diff) {
  // each held state y_c contributes |∂F/∂y_c|·(|y_c| + 1) to its rows' rounding
  const auto& diff = dae_.differential();
  std::fill(fixed_.begin(), fixed_.end(), 0.0);
  for (int c = 0; c < dae_.size(); ++c)
    if (diff[c])
      for (int p = dae_.column_start()[c]; p < dae_.column_start()[c + 1]; ++p)
        fixed_[dae_.row_index()[p]] += std::abs(jy_[p]) * (std::abs(y_diff[c]) + 1.0);
}

void AlgebraicSolve::project(double t, std::vector<double>& y, std::vector<double>& yp) {
  const int n = dae_.size();
  const auto& diff = dae_.differential();
  std::vector<double>& u = u_;
  u.resize(n);
  for (int i = 0; i < n; ++i) u[i] = diff[i] ? yp[i] : y[i];
  solve(t, y, u, /*reuse=*/true);
  for (int i = 0; i < n; ++i) (diff[i] ? yp[i] : y[i]) = u[i];
}

void consistent_initial_values(const Dae& dae, double t, std::vector<double>& y,
                               std::vector<double>& yp) {
  const int n = dae.size();
  const auto& diff = dae.differential();
  AlgebraicSolve algebraic(dae);
  auto solve_at = [&](double time, const std::vector<double>& y_diff, std::vector<double>& u) {
    algebraic.solve(time, y_diff, u, /*reuse=*/false);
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
  if (!std::isfinite(o.time))
    throw ParameterError("static.time (--time): must be a finite number of seconds (got " +
                         exact_text(o.time) + ")");
  if (!(o.tol > 0.0) || !std::isfinite(o.tol))
    throw ParameterError("static.tol: must be a positive finite number (got " + exact_text(o.tol) +
                         ")");
  if (!(o.pseudo_step > 0.0) || !std::isfinite(o.pseudo_step))
    throw ParameterError("static.pseudo_step: must be a positive finite number of seconds (got " +
                         exact_text(o.pseudo_step) + ")");
  if (o.max_iterations < 1)
    throw ParameterError("static.max_iterations: must be at least 1 (got " +
                         std::to_string(o.max_iterations) + ")");
  StaticResult result;
  if (n == 0) {  // every unknown is a constant (a World alone): already at rest
    result.y.resize(dae.full_size());
    Dae::Workspace ws = dae.make_workspace();
    dae.expand(o.time, nullptr, nullptr, result.y.data(), nullptr, ws);
    return result;
  }
  if (y_guess.empty()) {
    result.y = dae.start();
  } else {  // a full vector, as StaticResult::y
    if (static_cast<int>(y_guess.size()) != dae.full_size())
      throw ParameterError("static.y_guess: size must equal the number of unknowns, " +
                           std::to_string(dae.full_size()) + " (got " +
                           std::to_string(y_guess.size()) + ")");
    result.y.resize(n);
    dae.restrict(y_guess.data(), result.y.data());
  }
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
  double norm = static_norm(result.y), dtau = o.pseudo_step;
  std::string last_failure = "no convergence";
  for (result.pseudo_steps = 0; result.pseudo_steps < o.max_iterations; ++result.pseudo_steps) {
    // Newton on F(t, y, 0) once Δτ is effectively infinite, else one pseudo-time step
    cj = dtau > 1e12 ? 0.0 : 1.0 / dtau;
    y_prev = result.y;
    std::vector<double> y = result.y;
    // each pseudo-time step only needs to be accurate enough to keep going; the last, plain
    // Newton step is solved to the requested backward error
    const detail::NewtonOutcome step = newton.solve(g, y, cj == 0.0 ? o.tol : 1e-9, 12);
    result.newton_iterations += step.iterations;
    const double new_norm = step.converged ? static_norm(y) : INFINITY;
    if (!step.converged || !std::isfinite(new_norm)) {
      last_failure = step.failure;
      if (step.singular_column >= 0)
        last_failure += " (" + dae.variable_names()[step.singular_column] +
                        " is not determined: a free body or an unrestrained joint has no "
                        "equilibrium)";
      if (cj == 0.0) dtau = 1e6;  // the last Newton failed: go back to continuation
      dtau *= 0.25;
      if (dtau < 1e-12 * o.pseudo_step) break;
      continue;
    }
    result.y.swap(y);
    const double norm_before = norm;
    norm = new_norm;
    if (cj == 0.0) {  // Newton on the static equations themselves converged
      result.residual_norm = norm;
      std::vector<double> full(dae.full_size());
      dae.expand(o.time, result.y.data(), nullptr, full.data(), nullptr, ws);
      result.y.swap(full);
      return result;
    }
    // switched evolution relaxation, with a floor: Δτ grows at least geometrically, so that the
    // backward-Euler damping of the pseudo-motion becomes strong even where the residual
    // oscillates; a step that needed no Newton iteration is at rest already: go straight to plain
    // Newton
    dtau = step.iterations == 0
               ? 2e12
               : dtau * std::clamp(norm_before / std::max(norm, 1e-300), 1.5, 10.0);
  }
  result.residual_norm = norm;
  static_norm(result.y);
  std::ostringstream s;
  s << "static solve did not converge after " << result.pseudo_steps
    << " pseudo-time steps: " << last_failure
    << "; largest residuals: " << detail::largest(dae.equation_names(), r, 5)
    << "; if a body is free to fall or drift (a root, an unrestrained joint), the model has no "
       "static equilibrium: hold it by a joint, a spring or a support";
  throw SolverError(s.str());
}

}  // namespace flexframe
