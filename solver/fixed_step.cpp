#include "flexframe/solver/fixed_step.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "newton.hpp"

namespace flexframe::detail {

SolverStats simulate_fixed_step(const Dae& dae, const SolverOptions& o, const OutputFn& output,
                                FixedStepMethod& method) {
  const int n = dae.size();
  const auto& diff = dae.differential();
  const double scale = std::max({1.0, std::abs(o.t_start), std::abs(o.t_end)});
  std::vector<double> y = dae.start(), yp(n, 0.0);
  consistent_initial_values(dae, o.t_start, y, yp);
  method.restart(o.t_start, y, yp);
  SolverStats stats;
  output(o.t_start, y.data(), yp.data());
  ++stats.outputs;

  // inputs that jump split the run: no step crosses one, and the method restarts there from the
  // right-hand limit (as IDA does), so its history never mixes the two sides of a jump
  std::vector<double> jumps;
  for (double bp : dae.breakpoints())
    if (bp > o.t_start + 1e-12 * scale && bp < o.t_end) jumps.push_back(bp);
  std::size_t next_jump = 0;
  bool restart_pending = false;

  AlgebraicSolve projector(dae);
  // the same target as IDA's outputs (simulate_ida): well below the error asked for, and above
  // the rounding floor of a large beam, which the default 1e-13 is not
  projector.set_tolerance(std::max(1e-13, 1e-3 * o.rtol));
  std::vector<double> y_ahead(n), yp_ahead(n);
  // Outputs as IDA's: the algebraic y and the differential y' solve F = 0 at the step's
  // differential y; the algebraic y' by a forward difference over δ, as the initial values'.
  // The algebraic y of the last two outputs, to start the next projection from their linear
  // extrapolation (error O(dt_out²)) instead of the method's own algebraic values, which
  // generalized-α holds at its stage t_n + (1 − α_f)·h, an O(h) error: from those the simplified
  // Newton started near a backward error of 1 and took a fresh Newton matrix at most outputs
  // (1787 for 1001 outputs of ForceXZTorqueXZ at dt = dt_out = 1e-4, rtol 1e-6; 238 now). Only
  // for outputs at most 4 steps apart: further apart, O(dt_out²) is no better than O(h)
  // (PendulumChain at dt 1e-3, dt_out 0.2: 199 Newton matrices extrapolated, 181 not). Cleared
  // at a restart (an input's jump moves the algebraic unknowns).
  std::vector<double> y_last(n), y_before(n);
  double t_last = 0.0, t_before = 0.0;
  int history = 0;
  auto consistent_output = [&](double t) {
    method.state(y, yp);
    if (history == 2 && t - t_last <= 4.0 * stats.last_step * (1.0 + 1e-9)) {
      const double s = (t - t_last) / (t_last - t_before);
      for (int i = 0; i < n; ++i)
        if (!diff[i]) y[i] = y_last[i] + s * (y_last[i] - y_before[i]);
    }
    projector.project(t, y, yp);
    y_before.swap(y_last);
    y_last = y;
    t_before = t_last;
    t_last = t;
    history = std::min(history + 1, 2);
    const double delta = 1e-7 * std::max(1.0, std::abs(t));
    for (int i = 0; i < n; ++i) {
      y_ahead[i] = diff[i] ? y[i] + delta * yp[i] : y[i];
      yp_ahead[i] = yp[i];
    }
    projector.project(t + delta, y_ahead, yp_ahead);
    for (int i = 0; i < n; ++i)
      if (!diff[i]) yp[i] = (y_ahead[i] - y[i]) / delta;
  };

  double t = o.t_start;
  long steps = 0;
  for (long k = 1;; ++k) {
    double t_out = o.t_start + static_cast<double>(k) * o.dt_out;
    if (t_out > o.t_end - 1e-9 * o.dt_out) t_out = o.t_end;
    while (t < t_out) {
      if (restart_pending) {
        method.state(y, yp);
        consistent_initial_values(dae, t, y, yp);
        method.restart(t, y, yp);
        restart_pending = false;
        history = 0;
      }
      double t_stop = t_out;
      if (next_jump < jumps.size() && jumps[next_jump] < t_out - 1e-12 * scale) {
        t_stop = jumps[next_jump];
      }
      // the fewest equal steps of at most dt (1e-9: a multiple given in decimal stays one)
      const double span = t_stop - t;
      const long m = std::max(1L, static_cast<long>(std::ceil(span / o.dt - 1e-9)));
      const double h = span / static_cast<double>(m);
      for (long j = 1; j <= m; ++j) {
        if (o.stop_request && *o.stop_request) {
          std::ostringstream s;
          s << "interrupted at t = " << t << " s";
          throw Interrupted(s.str());
        }
        if (steps >= o.max_steps) {
          std::ostringstream s;
          s << method_name(o.method) << " stopped at t = " << t
            << " s: the run has taken all of its max_steps = " << o.max_steps
            << " steps (--max-steps); raise --max-steps or --dt";
          throw SolverError(s.str());
        }
        const double t_next = j == m ? t_stop : t + h;
        method.step(t, t_next - t, stats);
        ++steps;
        if (o.progress && steps % 64 == 0) o.progress(t_next, steps);  // between outputs
        stats.last_step = h;
        t = t_next;
      }
      if (next_jump < jumps.size() && t >= jumps[next_jump] - 1e-12 * scale) {
        ++next_jump;
        restart_pending = true;  // the output at a jump is its left-hand limit, as IDA's
      }
    }
    try {
      consistent_output(t_out);
    } catch (const Interrupted&) {
      throw;
    } catch (const SolverError& e) {
      std::ostringstream s;
      s << method_name(o.method) << (o.method == Method::rk4 ? " diverged" : " failed")
        << " at t = " << t_out << " s with dt = " << stats.last_step << " s: the output's "
        << e.what() << "; " << method.advice(stats.last_step);
      throw SolverError(s.str());
    }
    output(t_out, y.data(), yp.data());
    ++stats.outputs;
    if (o.progress) o.progress(t_out, steps);
    if (t_out >= o.t_end) break;
  }
  stats.steps = steps;
  // the outputs' work apart from the method's own, as IDA's (simulate_ida)
  stats.output_residual_evals = projector.residual_evals();
  stats.output_jacobian_evals = projector.jacobian_evals();
  return stats;
}

}  // namespace flexframe::detail
