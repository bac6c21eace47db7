#include "flexframe/solver/ida_solver.hpp"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"
#include "flexframe/solver/fixed_step.hpp"
#include "klu.hpp"
#include "newton.hpp"
#include "sundials_handles.hpp"

namespace flexframe {

using namespace detail;

namespace {

/// Everything the C callbacks need.
struct Problem {
  const Dae* dae;
  Dae::Workspace ws;
  std::string error;  ///< exception text or IDA's last message
  const volatile std::sig_atomic_t* stop_request = nullptr;
  bool stopped = false;
  int nonfinite_equation = -1;  ///< the last equation whose residual was NaN or inf
  // error weights (weights_cb)
  double rtol = 0.0, atol = 0.0;
  bool algebraic_error_test = false;
  std::vector<double> nominal{};  ///< per algebraic unknown: the largest |y_i| seen so far
  // SolverOptions::progress between outputs, from weights_cb (IDA calls it once per step)
  const std::function<void(double, long)>* progress = nullptr;
  void* ida = nullptr;
  long steps_before = 0;  ///< steps of the segments before IDAReInit
  long weight_calls = 0;
};

/// IDA's error weights, 1/(rtol·|y_i| + atol) for the states. An algebraic unknown at position
/// or velocity level (a node's position or velocity, an output such as E_kin) is weighted against
/// its nominal size, the largest |y_i| the run has seen: 1/(rtol·max(|y_i|, nominal_i) + atol).
/// So it takes part in the Newton convergence test with a real tolerance (with atol = 1e30, as
/// until issue 7, the corrector could accept such unknowns unconverged), and one that passes
/// through zero is not held to atol. An algebraic unknown at derivative level
/// (Dae::derivative_level: an acceleration, a cut flow) is left out of the test, as IDA leaves y'
/// out: its Newton error is cj = 1/h times the states' and is controlled through them. (So are
/// a massless body's cut flows and their rates, which no y' gives: Assembler::classify.) Testing it
/// made the start of a step-loaded beam fail: at h ≈ 1e-24 the rounding of the states, times
/// 1/h, swamps any tolerance (Beam15 at its defaults, ForceXZTorqueXZ at nelm ≥ 6 and rtol
/// 1e-10: IDA_CONV_FAIL at t ≈ 0). A leaf (Dae::leaf: an unknown no other equation reads, an
/// energy, an open frame's pose) is tested 1000 times more loosely: nothing depends on its Newton
/// error, and its rounding can be far above rtol·|y|. E_el = ½·qᵀ·K·q of a 320-element beam
/// rounds at 1e-7 of itself (cancellation in qᵀ·K·q); tested, it took IDA's Newton to 444
/// convergence failures in the first 0.04 s of ForceXZTorqueXZ at rtol 1e-6, left out to 186.
/// Left out entirely, a leaf drifts without bound: IDA scales a correction by 2/(1 + cj/cj_old)
/// when its matrix is older than the step, so one iteration leaves part of the leaf's error,
/// which the predictor carries on (TranslationY at rtol 1e-10, dt_out 1e-4: the open frame_b's
/// r_0[2] at 1e13 m inside IDA at t = 0.0017 s, and its projected output off by 9e-4 m after
/// Newton from there). IDASetSuppressAlg keeps every algebraic unknown out of the local error
/// test either way.
int weights_cb(N_Vector yy, N_Vector ewt, void* user) {
  auto* p = static_cast<Problem*>(user);
  if (p->progress && ++p->weight_calls % 64 == 0) {  // the callback keeps its own pace
    double t = 0.0;
    long steps = 0;
    IDAGetCurrentTime(p->ida, &t);
    IDAGetNumSteps(p->ida, &steps);
    (*p->progress)(t, p->steps_before + steps);
  }
  const double* y = N_VGetArrayPointer(yy);
  double* w = N_VGetArrayPointer(ewt);
  const std::vector<bool>& differential = p->dae->differential();
  const std::vector<bool>& derivative_level = p->dae->derivative_level();
  const std::vector<bool>& leaf = p->dae->leaf();
  constexpr double kUntested = 1e30;  // a size whose weight leaves the unknown out of the test
  constexpr double kLeafLoosening = 1e3;
  for (int i = 0; i < p->dae->size(); ++i) {
    double size = std::abs(y[i]);
    if (!differential[i] && !p->algebraic_error_test) {
      p->nominal[i] = std::max(p->nominal[i], size);
      size = derivative_level[i] ? kUntested
             : leaf[i]           ? kLeafLoosening * p->nominal[i]
                                 : p->nominal[i];
    }
    const double tol = p->rtol * size + p->atol;
    if (!(tol > 0.0) || !std::isfinite(tol)) return -1;
    w[i] = 1.0 / tol;
  }
  return 0;
}

int residual_cb(realtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto* p = static_cast<Problem*>(user);
  if (p->stop_request && *p->stop_request) {
    p->stopped = true;
    return -1;  // unrecoverable: IDASolve returns at once
  }
  try {
    double* r = N_VGetArrayPointer(rr);
    p->dae->residual(t, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), r, p->ws);
    for (int i = 0; i < p->dae->size(); ++i)
      if (!std::isfinite(r[i])) {
        p->nonfinite_equation = i;
        return 1;  // recoverable: IDA retries with a smaller step
      }
    return 0;
  } catch (const std::exception& e) {
    p->error = e.what();
    return -1;
  }
}

int jacobian_cb(realtype t, realtype cj, N_Vector yy, N_Vector yp, N_Vector, SUNMatrix J,
                void* user, N_Vector, N_Vector, N_Vector) {
  auto* p = static_cast<Problem*>(user);
  try {
    load_pattern(*p->dae, J);
    p->dae->jacobian(t, cj, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), SM_DATA_S(J), p->ws);
    return 0;
  } catch (const std::exception& e) {
    p->error = e.what();
    return -1;
  }
}

void error_cb(int code, const char* module, const char* function, char* msg, void* user) {
  if (code >= 0) return;  // warnings must not replace the message of the error that follows
  auto* p = static_cast<Problem*>(user);
  p->error = std::string(module) + "." + function + ": " + msg;
}

/// IDA's name of a return code (IDAGetReturnFlagName allocates the string it returns).
std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

double span_scale(const SolverOptions& o) {
  return std::max({1.0, std::abs(o.t_start), std::abs(o.t_end)});
}

/// The shortest run, relative to span_scale(): IDA's first steps need room above its rounding.
constexpr double kMinSpan = 1e-12;

/// The number of output rows: t_start, every dt_out after it, and t_end.
double output_rows(const SolverOptions& o) {
  return std::ceil((o.t_end - o.t_start) / o.dt_out - 1e-9) + 1.0;
}

}  // namespace

void check_solver_options(const SolverOptions& o) {
  // `what` names the option as SolverOptions and as the command line spell it
  auto fail = [](const std::string& what, const std::string& rule, double v) {
    throw ParameterError("solver." + what + ": " + rule + " (got " + exact_text(v) + ")");
  };
  if (!std::isfinite(o.t_start)) fail("t_start", "must be a finite number of seconds", o.t_start);
  if (!std::isfinite(o.t_end) || !(o.t_end > o.t_start))
    fail("t_end (--t-end)", "must be a finite time after t_start = " + exact_text(o.t_start) + " s",
         o.t_end);
  // IDA cannot resolve a shorter span: its first step would be below its rounding floor
  if (o.t_end - o.t_start < kMinSpan * span_scale(o))
    fail("t_end (--t-end)",
         "the run must span at least " + exact_text(kMinSpan * span_scale(o)) + " s", o.t_end);
  if (!(o.dt_out > 0.0) || !std::isfinite(o.dt_out))
    fail("dt_out (--dt-out)", "must be a positive finite number of seconds", o.dt_out);
  // below 1e-14 the tolerance is under the rounding of the states; above 0.1 nothing is accurate
  if (!(o.rtol >= 1e-14 && o.rtol <= 0.1))
    fail("rtol (--rtol)", "must lie in [1e-14, 0.1]", o.rtol);
  if (!(o.atol > 0.0) || !std::isfinite(o.atol))
    fail("atol (--atol)", "must be a positive finite number", o.atol);
  if (!(o.max_step >= 0.0) || !std::isfinite(o.max_step))
    fail("max_step (--max-step)", "must be a finite number of seconds, >= 0 (0: no limit)",
         o.max_step);
  if (o.max_steps <= 0)
    fail("max_steps (--max-steps)", "must be positive", static_cast<double>(o.max_steps));
  if (o.max_outputs <= 0)
    fail("max_outputs (--max-rows)", "must be positive", static_cast<double>(o.max_outputs));
  if (o.method != Method::ida && o.method != Method::genalpha && o.method != Method::rk4)
    fail("method (--method)", "must be ida, genalpha or rk4", static_cast<double>(o.method));
  if (o.method != Method::ida) {
    // the fixed-step methods put outputs on steps: a step longer than the output interval
    // would have to be cut anyway, so it is refused rather than silently changed
    if (!(o.dt > 0.0) || !std::isfinite(o.dt) || o.dt > o.dt_out * (1.0 + 1e-9))
      fail("dt (--dt)",
           std::string("the step of ") + method_name(o.method) +
               " must be a positive finite number of seconds, at most dt_out = " +
               exact_text(o.dt_out) + " s (outputs fall on steps; raise --dt-out or lower --dt)",
           o.dt);
    if (o.dt < kMinSpan * span_scale(o))
      fail("dt (--dt)",
           "must be at least " + exact_text(kMinSpan * span_scale(o)) +
               " s: a shorter step is lost in the rounding of t",
           o.dt);
    if ((o.t_end - o.t_start) / o.dt > static_cast<double>(o.max_steps)) {
      std::ostringstream s;
      s << "solver.dt (--dt): t = " << o.t_start << " .. " << o.t_end << " s in steps of " << o.dt
        << " s takes more than max_steps = " << o.max_steps
        << " steps (--max-steps); raise --dt or --max-steps";
      throw ParameterError(s.str());
    }
  }
  if (!(o.rho_inf >= 0.0 && o.rho_inf <= 1.0))
    fail("rho_inf (--rho-inf)",
         "the spectral radius at infinity must lie in [0, 1] (0: highest modes removed within a "
         "step, 1: nothing damped)",
         o.rho_inf);
  const double rows = output_rows(o);
  if (rows > static_cast<double>(o.max_outputs)) {
    std::ostringstream s;
    s << "solver.dt_out (--dt-out): t = " << o.t_start << " .. " << o.t_end << " s every "
      << o.dt_out << " s gives " << rows
      << " output rows, more than max_outputs = " << o.max_outputs
      << " (--max-rows); raise --dt-out, or --max-rows if that many are meant";
    throw ParameterError(s.str());
  }
}

namespace {

/// What to change when IDA stops with `code`.
std::string hint(int code) {
  switch (code) {
    case IDA_TOO_MUCH_ACC:
      return "the tolerances ask for more than double precision holds: raise --rtol or --atol";
    case IDA_ERR_FAIL:
      return "the error test failed repeatedly at a tiny step: the motion may jump or become "
             "singular here; check the model near this time, or try a smaller --max-step";
    case IDA_CONV_FAIL:
    case IDA_LSETUP_FAIL:
    case IDA_LSOLVE_FAIL:
      return "Newton's method failed repeatedly at a tiny step: the model may be singular or "
             "lose a solution near this time (a joint at a dead point, a load beyond what the "
             "model can carry); try a tighter --rtol or a smaller --max-step";
    case IDA_REP_RES_ERR:
      return "the residual was NaN or inf at every try: the state left the range where the "
             "model is defined";
    default:
      return "";
  }
}

}  // namespace

std::string SolverStats::to_text() const {
  std::ostringstream s;
  s << "steps " << steps << ", residual evaluations " << residual_evals << ", Jacobian evaluations "
    << jacobian_evals << ", linear solver setups " << linear_setups << ", Newton iterations "
    << nonlinear_iterations << ", Newton failures " << nonlinear_failures
    << ", error test failures " << error_test_failures << ", outputs " << outputs;
  if (output_residual_evals > 0)
    s << " (projection: " << output_residual_evals << " residuals, " << output_jacobian_evals
      << " Newton matrices)";
  s << ", last step " << last_step << " s";
  return s.str();
}

namespace {

SolverStats simulate_ida(const Dae& dae, const SolverOptions& o, const OutputFn& output) {
  const int n = dae.size();
  // Newton to full precision first (also gives the algebraic y' IDA's predictor starts from);
  // IDACalcIC then confirms them.
  std::vector<double> y0 = dae.start(), yp0(n, 0.0);
  consistent_initial_values(dae, o.t_start, y0, yp0);
  Context ctx = make_context();
  Vector y(N_VNew_Serial(n, ctx.get())), yp(N_VNew_Serial(n, ctx.get())),
      id(N_VNew_Serial(n, ctx.get()));
  for (int i = 0; i < n; ++i) {
    NV_Ith_S(y.get(), i) = y0[i];
    NV_Ith_S(yp.get(), i) = yp0[i];
    NV_Ith_S(id.get(), i) = dae.differential()[i] ? 1.0 : 0.0;
  }
  Problem problem{&dae, dae.make_workspace(), {}};
  problem.stop_request = o.stop_request;
  // declared before the IDA memory, so destroyed after it (the SUNDIALS examples' order)
  Matrix J(SUNSparseMatrix(n, n, dae.nnz(), CSC_MAT, ctx.get()));
  load_pattern(dae, J.get());
  LinearSolver ls(SUNLinSol_KLU(y.get(), J.get(), ctx.get()));
  Ida mem(IDACreate(ctx.get()));
  void* ida = mem.get();
  if (!ida || !J || !ls) throw SolverError("could not create the IDA solver");
  // KLU factors afresh (klu_factor, with pivoting) at every setup, that is at every Jacobian
  // evaluation, on one symbolic analysis for the run (solver/klu.hpp): its default refactor
  // keeps the pivots of its first factorisation, which go stale as cj moves the weight between
  // the y and y' columns, and its rcond check does not always notice (a beam under a step load
  // then fails to converge at h = 1e-25). The analysis depends on the pattern alone, so
  // SUNLinSol_KLUReInit's fresh one at every Jacobian (the earlier way to factor afresh) gave
  // the same ordering, and the same factors, at the cost of a klu_analyze each time.
  factor_afresh_at_every_setup(ls.get());
  int flag = IDAInit(ida, residual_cb, o.t_start, y.get(), yp.get());
  flag |= IDASetUserData(ida, &problem);
  flag |= IDASetErrHandlerFn(ida, error_cb, &problem);
  problem.rtol = o.rtol;
  problem.atol = o.atol;
  problem.algebraic_error_test = o.algebraic_error_test;
  problem.nominal.assign(n, 0.0);
  if (o.progress) {
    problem.progress = &o.progress;
    problem.ida = ida;
  }
  flag |= IDAWFtolerances(ida, weights_cb);
  flag |= IDASetLinearSolver(ida, ls.get(), J.get());
  flag |= IDASetJacFn(ida, jacobian_cb);
  flag |= IDASetId(ida, id.get());
  flag |= IDASetMaxNumSteps(ida, o.max_steps);
  flag |= IDASetStopTime(ida, o.t_end);
  if (o.max_step > 0.0) flag |= IDASetMaxStep(ida, o.max_step);
  // The algebraic unknowns (node kinematics down to accelerations, flows) follow from the states;
  // testing them too makes IDA resolve every stiff transient of an acceleration (a beam's high
  // modes) and stall at h = 1e-22. Outputs are projected instead (below), so they stay exact.
  if (!o.algebraic_error_test) flag |= IDASetSuppressAlg(ida, SUNTRUE);
  if (flag != IDA_SUCCESS) throw SolverError("IDA set-up failed: " + problem.error);

  const double t_first = o.t_start + std::min(o.dt_out, o.t_end - o.t_start);
  // IDACalcIC confirms the Newton result. Its own Newton works on IDA's unscaled weighted norm
  // and can stall where ours has already converged (a 15-element beam): then ours stands.
  flag = IDACalcIC(ida, IDA_YA_YDP_INIT, t_first);
  if (flag < 0) {
    for (int i = 0; i < n; ++i) {
      NV_Ith_S(y.get(), i) = y0[i];
      NV_Ith_S(yp.get(), i) = yp0[i];
    }
    if (IDAReInit(ida, o.t_start, y.get(), yp.get()) != IDA_SUCCESS)
      throw SolverError("IDAReInit failed after IDACalcIC (" + flag_name(flag) + ")");
  } else {
    IDAGetConsistentIC(ida, y.get(), yp.get());
  }
  SolverStats stats;
  output(o.t_start, NV_DATA_S(y.get()), NV_DATA_S(yp.get()));
  ++stats.outputs;

  // Inputs that jump (steps, ramp corners) split the run into segments: integrate to the jump,
  // restart with consistent values from the right-hand limit. IDA never steps across one.
  std::vector<double> segment_ends;
  for (double bp : dae.breakpoints())
    if (bp > o.t_start + 1e-12 * span_scale(o) && bp < o.t_end) segment_ends.push_back(bp);
  segment_ends.push_back(o.t_end);
  std::size_t segment = 0;
  IDASetStopTime(ida, segment_ends[0]);

  auto fail = [&](int code) {
    Vector ewt(N_VNew_Serial(n, ctx.get())), ele(N_VNew_Serial(n, ctx.get()));
    IDAGetErrWeights(ida, ewt.get());
    IDAGetEstLocalErrors(ida, ele.get());
    std::vector<double> weighted(n);
    for (int i = 0; i < n; ++i) weighted[i] = NV_Ith_S(ewt.get(), i) * NV_Ith_S(ele.get(), i);
    double t_fail = 0.0, h = 0.0;
    IDAGetCurrentTime(ida, &t_fail);
    IDAGetCurrentStep(ida, &h);
    if (problem.stopped) {
      std::ostringstream s;
      s << "interrupted at t = " << t_fail << " s";
      throw Interrupted(s.str());
    }
    std::ostringstream s;
    if (code == IDA_TOO_MUCH_WORK) {  // IDA's per-call limit is what is left of the run's
      s << "IDA stopped at t = " << t_fail << " s (step " << h
        << " s): the run has taken all of its max_steps = " << o.max_steps
        << " steps (--max-steps); raise --max-steps, or loosen --rtol if the model is stiff";
      throw SolverError(s.str());
    }
    s << "IDA failed at t = " << t_fail << " s (step " << h << " s) with " << flag_name(code)
      << " (" << code << ")";
    if (!problem.error.empty()) s << ": " << problem.error;
    if (problem.nonfinite_equation >= 0)
      s << "; last non-finite residual: " << dae.equation_names()[problem.nonfinite_equation];
    s << "; largest weighted local errors: " << largest(dae.variable_names(), weighted, 5);
    const std::string what = hint(code);
    if (!what.empty()) s << "; " << what;
    throw SolverError(s.str());
  };
  auto add_counters = [&](SolverStats& total) {
    long v = 0;
    IDAGetNumSteps(ida, &v), total.steps += v;
    IDAGetNumResEvals(ida, &v), total.residual_evals += v;
    IDAGetNumJacEvals(ida, &v), total.jacobian_evals += v;
    IDAGetNumLinSolvSetups(ida, &v), total.linear_setups += v;
    IDAGetNumNonlinSolvIters(ida, &v), total.nonlinear_iterations += v;
    IDAGetNumNonlinSolvConvFails(ida, &v), total.nonlinear_failures += v;
    IDAGetNumErrTestFails(ida, &v), total.error_test_failures += v;
    IDAGetLastStep(ida, &total.last_step);
  };
  SolverStats done;  // counters of finished segments (IDAReInit resets IDA's)
  AlgebraicSolve projector(dae);
  // The projection's backward error perturbs the algebraic unknowns as a relative error of that
  // size in the states would (its row sizes include the states' terms): 1e-3·rtol keeps it a
  // thousand times below the integration error. At 1e-13, the rounding floor of a large beam,
  // the simplified Newton stalled and every output fell back to a full Newton with fresh
  // Jacobians (ForceXZTorqueXZ at nelm 20 and dt_out 1e-4: 30 s of CPU against 0.35 s for the
  // bare linear ODE, `flexframe bench overhead`).
  projector.set_tolerance(std::max(1e-13, 1e-3 * o.rtol));
  std::vector<double> y_out, yp_out;
  auto solve_to = [&](double t_target, double& t_ret) {
    SolverStats now = done;
    add_counters(now);
    if (now.steps >= o.max_steps) {
      double t_now = 0.0;
      IDAGetCurrentTime(ida, &t_now);
      std::ostringstream msg;
      msg << "IDA stopped at t = " << t_now
          << " s: the run has taken all of its max_steps = " << o.max_steps
          << " steps (--max-steps); raise --max-steps, or loosen --rtol if the model is stiff";
      throw SolverError(msg.str());
    }
    IDASetMaxNumSteps(ida, o.max_steps - now.steps);  // IDA's limit is per call, ours per run
    const int code = IDASolve(ida, t_target, &t_ret, y.get(), yp.get(), IDA_NORMAL);
    if (code < 0) fail(code);
  };

  for (long k = 1;; ++k) {
    double t_out = o.t_start + static_cast<double>(k) * o.dt_out;
    if (t_out > o.t_end - 1e-9 * o.dt_out) t_out = o.t_end;
    double t_ret = 0.0;
    while (t_out > segment_ends[segment] && segment + 1 < segment_ends.size()) {
      const double t_jump = segment_ends[segment];
      solve_to(t_jump, t_ret);
      std::vector<double> yv(NV_DATA_S(y.get()), NV_DATA_S(y.get()) + n),
          ypv(NV_DATA_S(yp.get()), NV_DATA_S(yp.get()) + n);
      consistent_initial_values(dae, t_jump, yv, ypv);
      std::copy(yv.begin(), yv.end(), NV_DATA_S(y.get()));
      std::copy(ypv.begin(), ypv.end(), NV_DATA_S(yp.get()));
      add_counters(done);
      problem.steps_before = done.steps;
      if (IDAReInit(ida, t_jump, y.get(), yp.get()) != IDA_SUCCESS)
        throw SolverError("IDAReInit failed at t = " + std::to_string(t_jump) + " s");
      IDASetStopTime(ida, segment_ends[++segment]);
    }
    solve_to(t_out, t_ret);
    if (o.algebraic_error_test) {
      output(t_ret, NV_DATA_S(y.get()), NV_DATA_S(yp.get()));
    } else {  // algebraic values consistent with the interpolated states
      y_out.assign(NV_DATA_S(y.get()), NV_DATA_S(y.get()) + n);
      yp_out.assign(NV_DATA_S(yp.get()), NV_DATA_S(yp.get()) + n);
      projector.project(t_ret, y_out, yp_out);
      output(t_ret, y_out.data(), yp_out.data());
    }
    ++stats.outputs;
    if (o.progress) {
      SolverStats now = done;
      add_counters(now);
      o.progress(t_ret, now.steps);
    }
    if (t_out >= o.t_end) break;
  }
  const int outputs = stats.outputs;
  stats = done;
  add_counters(stats);
  stats.outputs = outputs;
  stats.output_residual_evals = projector.residual_evals();
  stats.output_jacobian_evals = projector.jacobian_evals();
  return stats;
}

}  // namespace

const char* method_name(Method m) {
  switch (m) {
    case Method::ida:
      return "ida";
    case Method::genalpha:
      return "genalpha";
    case Method::rk4:
      return "rk4";
  }
  return "unknown";
}

SolverStats simulate(const Dae& dae, const SolverOptions& o, const OutputFn& full_output) {
  check_solver_options(o);
  // the solvers integrate the reduced unknowns; the caller sees every unknown
  std::vector<double> y_full(dae.full_size()), yp_full(dae.full_size());
  Dae::Workspace ws = dae.make_workspace();
  const OutputFn output = [&](double t, const double* y, const double* yp) {
    dae.expand(t, y, yp, y_full.data(), yp_full.data(), ws);
    full_output(t, y_full.data(), yp_full.data());
  };
  if (dae.size() == 0) {  // every unknown is a constant or assigned (a World alone, prescribed
                          // motion): nothing to integrate
    SolverStats stats;
    for (long k = 0;; ++k) {
      double t = o.t_start + static_cast<double>(k) * o.dt_out;
      if (t > o.t_end - 1e-9 * o.dt_out) t = o.t_end;
      if (o.stop_request && *o.stop_request) {
        std::ostringstream s;
        s << "interrupted at t = " << t << " s";
        throw Interrupted(s.str());
      }
      output(t, nullptr, nullptr);
      ++stats.outputs;
      if (t >= o.t_end) break;
    }
    return stats;
  }
  switch (o.method) {
    case Method::genalpha:
      return simulate_fixed_step(dae, o, output, *make_genalpha(dae, o));
    case Method::rk4:
      return simulate_fixed_step(dae, o, output, *make_rk4(dae, o));
    case Method::ida:
      break;
  }
  return simulate_ida(dae, o, output);
}

}  // namespace flexframe
