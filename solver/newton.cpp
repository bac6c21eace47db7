#include "solver/newton.hpp"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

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

NewtonOutcome newton(const Dae& dae, const NewtonSystem& g, std::vector<double>& u, double tol,
                     int max_iterations, const std::string& what) {
  const int n = dae.size();
  Context ctx = make_context();
  Vector x(N_VNew_Serial(n, ctx.get())), b(N_VNew_Serial(n, ctx.get()));
  Matrix J(SUNSparseMatrix(n, n, dae.nnz(), CSC_MAT, ctx.get()));
  LinearSolver ls(SUNLinSol_KLU(x.get(), J.get(), ctx.get()));
  if (!J || !ls || SUNLinSolInitialize(ls.get()) != 0)
    throw SolverError(what + ": could not create the KLU solver");
  std::vector<double> r(n), trial(n), r_trial(n);
  g.residual(u, r);
  const double scale = std::max(1.0, max_norm(r));
  NewtonOutcome out;
  for (;; ++out.iterations) {
    out.residual_norm = max_norm(r);
    if (out.residual_norm <= tol * scale) return out;
    if (out.iterations == max_iterations) break;
    load_pattern(dae, J.get());
    g.jacobian(u, SM_DATA_S(J.get()));
    if (SUNLinSolSetup(ls.get(), J.get()) != 0)
      throw SolverError(what + ": the Jacobian is singular at Newton iteration " +
                        std::to_string(out.iterations) +
                        "; largest residuals: " + largest(dae.equation_names(), r, 5));
    for (int i = 0; i < n; ++i) NV_Ith_S(b.get(), i) = -r[i];
    if (SUNLinSolSolve(ls.get(), J.get(), x.get(), b.get(), 0.0) != 0)
      throw SolverError(what + ": the KLU solve failed");
    double step = 1.0;
    for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
      for (int i = 0; i < n; ++i) trial[i] = u[i] + step * NV_Ith_S(x.get(), i);
      g.residual(trial, r_trial);
      if (max_norm(r_trial) < out.residual_norm) break;
    }
    u.swap(trial);
    r.swap(r_trial);
  }
  std::ostringstream s;
  s << what << ": Newton did not converge in " << max_iterations
    << " iterations; largest residuals: " << largest(dae.equation_names(), r, 5);
  throw SolverError(s.str());
}

void consistent_initial_values(const Dae& dae, double t, std::vector<double>& y,
                               std::vector<double>& yp) {
  const int n = dae.size();
  const auto& diff = dae.differential();
  auto ws = dae.make_workspace();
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
    newton(dae, g, u, 1e-13, 60, "consistent initial values at t = " + std::to_string(time) + " s");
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
  StaticResult result;
  result.y = y_guess.empty() ? dae.start() : std::move(y_guess);
  if (static_cast<int>(result.y.size()) != n)
    throw ParameterError("static.y_guess: size must equal the number of unknowns (" +
                         std::to_string(result.y.size()) + ")");
  auto ws = dae.make_workspace();
  const std::vector<double> zero(n, 0.0);
  detail::NewtonSystem g;
  g.residual = [&](const std::vector<double>& y, std::vector<double>& r) {
    dae.residual(o.time, y.data(), zero.data(), r.data(), ws);
  };
  g.jacobian = [&](const std::vector<double>& y, double* values) {
    dae.jacobian(o.time, 0.0, y.data(), zero.data(), values, ws);  // dF/dy at y' = 0
  };
  const auto out =
      detail::newton(dae, g, result.y, o.tol, o.max_iterations,
                     "static solve (a free body or an unrestrained joint has no equilibrium)");
  result.iterations = out.iterations;
  result.residual_norm = out.residual_norm;
  return result;
}

}  // namespace flexframe
