#include "app/bench.hpp"

#include <sys/time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/plot.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/text.hpp"
#include "models/bare_ode.hpp"
#include "models/modal_reference.hpp"

namespace flexframe::cli {

namespace {

/// The median of a few timings (they are noisy on a shared machine).
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// A run's first repetition longer than this is not repeated [s].
constexpr double kRepeatLimit = 5.0;

/// Set by SIGALRM when a run's budget is used up; the solver polls it (stop_request).
volatile std::sig_atomic_t g_over_budget = 0;

extern "C" void on_alarm(int) {
  g_over_budget = 1;
}

/// SIGALRM after `seconds` of wall time while it lives.
class BudgetAlarm {
 public:
  explicit BudgetAlarm(double seconds) {
    g_over_budget = 0;
    std::signal(SIGALRM, on_alarm);
    itimerval t{};
    t.it_value.tv_sec = static_cast<time_t>(seconds);
    t.it_value.tv_usec = static_cast<suseconds_t>(1e6 * (seconds - std::floor(seconds)));
    setitimer(ITIMER_REAL, &t, nullptr);
  }
  ~BudgetAlarm() {
    itimerval t{};
    setitimer(ITIMER_REAL, &t, nullptr);
    std::signal(SIGALRM, SIG_DFL);
  }
  BudgetAlarm(const BudgetAlarm&) = delete;
  BudgetAlarm& operator=(const BudgetAlarm&) = delete;
};

/// The first clause of an error message, for a table cell: "rk4 diverged at t = 0.0004 s with
/// dt = 3e-05 s" of "rk4 diverged at t = 0.0004 s with dt = 3e-05 s (...); use ...".
std::string short_reason(const std::string& what) {
  std::string s = what.substr(0, what.find_first_of("(;\n"));
  while (!s.empty() && (s.back() == ' ' || s.back() == ':' || s.back() == ',')) s.pop_back();
  if (s.size() > 90) s = s.substr(0, 87) + "...";
  return s;
}

/// A CSV field, quoted as RFC 4180 asks when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"' ? std::string("\"\"") : std::string(1, c));
  return q + "\"";
}

std::string sig(double v, int digits = 4) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

/// One measured configuration: `repetitions` runs of simulate, their medians.
struct Timed {
  std::string status = "ok";     ///< ok, "failed: why" (SolverError) or "skipped: why"
  SolverStats stats;             ///< of the last repetition (every repetition does the same work)
  double wall = NAN, cpu = NAN;  ///< medians [s]; of the failing run for a failure
  int repetitions = 0;
  bool ok() const { return status == "ok"; }
};

/// simulate() up to `repeat` times (once when the first run takes more than kRepeatLimit), each
/// within `budget` seconds of wall time; `output` sees the first repetition's outputs.
Timed timed_runs(const Dae& dae, SolverOptions o, int repeat, double budget,
                 const OutputFn& output) {
  Timed r;
  std::vector<double> walls, cpus;
  o.stop_request = &g_over_budget;
  const OutputFn none = [](double, const double*, const double*) {};
  for (int k = 0; k < repeat; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    auto lap = [&] {
      walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
      cpus.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    };
    try {
      BudgetAlarm alarm(budget);
      r.stats = simulate(dae, o, k == 0 && output ? output : none);
    } catch (const Interrupted&) {
      // a later repetition over the budget keeps the ones before it
      if (k == 0) r.status = "skipped: budget (stopped after " + sig(budget) + " s)";
      break;
    } catch (const SolverError& e) {
      if (k == 0) {
        lap();
        r.status = "failed: " + short_reason(e.what());
      }
      break;
    } catch (const ParameterError& e) {
      r.status = "skipped: " + short_reason(e.what());
      break;
    }
    lap();
    if (walls.back() > kRepeatLimit) break;
  }
  if (!walls.empty()) {
    r.wall = median(walls);
    r.cpu = median(cpus);
  }
  r.repetitions = r.ok() ? static_cast<int>(walls.size()) : 0;
  return r;
}

/// --repeat and --budget, checked.
double checked_budget(const StudyArgs& a) {
  if (a.repeat < 1 || a.repeat > 100)
    throw ParameterError("--repeat must be a whole number from 1 to 100, got " +
                         std::to_string(a.repeat));
  if (a.out_dir.empty()) throw ParameterError("--out DIR is required");
  if (a.budget.empty()) return 60.0;
  return number_option("--budget", a.budget, "a positive finite number of seconds (per run)",
                       [](double v) { return v > 0.0 && v <= 1e6; });
}

/// Least-squares slope of log y against log x over the points with both positive.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y, int& used) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  used = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0 && y[i] > 0 && std::isfinite(y[i]))) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    ++used;
  }
  if (used < 2) return NAN;
  const double n = used;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

const char* kStatsHeader =
    "steps,residual_evals,jacobian_evals,linear_setups,output_residual_evals,"
    "output_jacobian_evals";

std::string stats_fields(const Timed& r) {
  if (!r.ok()) return ",,,,,";
  const SolverStats& s = r.stats;
  std::ostringstream o;
  o << s.steps << "," << s.residual_evals << "," << s.jacobian_evals << "," << s.linear_setups
    << "," << s.output_residual_evals << "," << s.output_jacobian_evals;
  return o.str();
}

/// One planned run of the work-precision study.
struct WpPoint {
  Method method;
  double parameter;  ///< rtol (ida) or dt (genalpha, rk4)
  int variant = 0;   ///< which of the study's builds (a --modes entry)
  Timed result;
  double error = NAN;  ///< max over the history of |u_tip − u_ref| / max |u_ref|
};

/// Draws the chart, or says on stderr why there is none (the CSV stands either way).
void write_chart(const LogLogChart& chart, const std::string& svg_path) {
  const std::string err = plot_loglog(chart);
  if (err.empty())
    std::cout << "wrote " << svg_path << "\n";
  else
    std::cerr << "warning: no chart: " << err << "\n";
}

}  // namespace

int bench_overhead(const OverheadArgs& a) {
  if (a.repeat < 1 || a.repeat > 100)
    throw ParameterError("--repeat must be a whole number from 1 to 100, got " +
                         std::to_string(a.repeat));
  Built b = build(a.run.model, a.run.sets, !a.run.no_reduce);
  const SolverOptions o = solver_options(*b.spec, a.run);
  const std::unique_ptr<Model> bare_model = bare_linear_ode(*b.model, b.dae);
  const Dae bare = assemble(*bare_model, b.spec->name + " (bare ODE)");
  // the columns both have: the beam's q[i]
  std::vector<std::pair<int, int>> q;  // (model variable, bare variable)
  for (const std::string& name : bare.variable_names())
    if (name.find(".q[") != std::string::npos) q.emplace_back(b.dae.find(name), bare.find(name));
  struct Timed {
    SolverStats stats;
    std::vector<double> cpu;
    std::vector<std::vector<double>> q;  // per output, of the first run
  };
  auto time_runs = [&](const Dae& dae, bool is_model) {
    Timed r;
    for (int k = 0; k < a.repeat; ++k) {
      const std::clock_t start = std::clock();
      r.stats = simulate(dae, o, [&](double, const double* y, const double*) {
        if (k > 0) return;
        std::vector<double> row;
        for (const auto& [model_var, bare_var] : q)
          row.push_back(y[is_model ? model_var : bare_var]);
        r.q.push_back(std::move(row));
      });
      r.cpu.push_back(static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC);
    }
    return r;
  };
  std::cout << b.spec->name << ": " << b.dae.size() << " unknowns for the solver"
            << (a.run.no_reduce ? " (reduction off)" : "") << " against the bare ODE's "
            << bare.size() << "; t = " << o.t_start << " .. " << o.t_end << " s, dt_out "
            << o.dt_out << " s, " << method_name(o.method) << ", rtol " << o.rtol << ", atol "
            << o.atol << "; median of " << a.repeat << " runs each\n";
  const Timed model = time_runs(b.dae, true);
  const Timed plain = time_runs(bare, false);
  double gap = 0.0, size = 0.0;
  for (std::size_t k = 0; k < model.q.size() && k < plain.q.size(); ++k)
    for (std::size_t i = 0; i < q.size(); ++i) {
      gap = std::max(gap, std::abs(model.q[k][i] - plain.q[k][i]));
      size = std::max(size, std::abs(model.q[k][i]));
    }
  auto line = [&](const char* what, const Timed& r) {
    std::cout << std::left << std::setw(9) << what << std::right << " cpu " << std::setprecision(4)
              << median(r.cpu) << " s, steps " << r.stats.steps << ", residuals "
              << r.stats.residual_evals << ", Jacobians " << r.stats.jacobian_evals << ", "
              << std::setprecision(3) << 1e6 * median(r.cpu) / std::max(1L, r.stats.steps)
              << " us per step\n";
  };
  line("model", model);
  line("bare ODE", plain);
  std::cout << "overhead: " << std::setprecision(3) << median(model.cpu) / median(plain.cpu)
            << "x the bare ODE's CPU time\n";
  std::cout << "q histories apart by " << std::setprecision(3) << (size > 0 ? gap / size : gap)
            << " of max|q| (the model is linear with the thesis's torque port)\n";
  return 0;
}

namespace {

/// One build of a work-precision study: the model with a choice of modes.
struct WpVariant {
  std::string label;  ///< "full beam", "6 modes", "auto 0.001"
  std::string modes;  ///< the --modes entry ("" when no --modes)
  Built built;
  std::vector<int> tip;  ///< the tip displacement u_b[1..3], reference order
};

bool is_modal_parameter(const std::string& set) {
  for (const char* p : {"modes=", "f_max=", "mode_tol=", "quasi_static="})
    if (set.rfind(p, 0) == 0) return true;
  return false;
}

/// The --set list of entry `e` of --modes: "0" (the full beam), "n", "auto", "auto:TOL" or
/// "qs" (quasi-static axial and torsion).
std::vector<std::string> sets_for_modes(std::vector<std::string> sets, const std::string& e) {
  auto bad = [&](const std::string& why) {
    return ParameterError("--modes: entry '" + e + "' " + why +
                          "; entries are 0 (the full beam), n, auto, auto:TOL or qs");
  };
  if (e == "qs") {
    sets.push_back("quasi_static=1");
  } else if (e.rfind("auto", 0) == 0) {
    sets.push_back("modes=auto");
    if (e.size() > 4) {
      double tol = 0.0;
      std::string why;
      if (e[4] != ':' || !parse_number(e.substr(5), tol, why)) throw bad("is not auto:TOL");
      sets.push_back("mode_tol=" + e.substr(5));
    }
  } else {
    double n = 0.0;
    std::string why;
    if (!parse_number(e, n, why) || n < 0 || n != std::floor(n)) throw bad("is not a count");
    sets.push_back("modes=" + e);
  }
  return sets;
}

}  // namespace

int bench_wp(const StudyArgs& a) {
  const double budget = checked_budget(a);
  // the reference is the exact solution of the full FE beam (the model without its modal
  // choice), so that a modal beam's error includes what its truncation leaves out
  std::vector<std::string> full_sets;
  bool modal_given = false;
  for (const std::string& s : a.run.sets) {
    if (is_modal_parameter(s))
      modal_given = true;
    else
      full_sets.push_back(s);
  }
  std::vector<std::string> entries;
  if (!a.modes.empty()) {
    if (modal_given)
      throw ParameterError(
          "--modes: chooses the modes of each run; give no --set modes, f_max or "
          "mode_tol with it");
    std::stringstream in(a.modes);
    for (std::string e; std::getline(in, e, ',');) {
      const auto first = e.find_first_not_of(' '), last = e.find_last_not_of(' ');
      if (first != std::string::npos) entries.push_back(e.substr(first, last - first + 1));
    }
    if (entries.empty()) throw ParameterError("--modes '" + a.modes + "': no entries");
  }
  Built full = build(a.run.model, full_sets);
  const ModelSpec& spec = *full.spec;
  RunArgs ra = a.run;
  if (a.quick && ra.t_end.empty()) ra.t_end = "0.02";
  const SolverOptions base = solver_options(*full.spec, ra);
  const std::vector<double> times = output_times(base.t_start, base.t_end, base.dt_out);
  // the exact solution on the output grid (ModelError for a scene it cannot do)
  const ReferenceTable ref = modal_reference(*full.model, full.dae, times);
  std::vector<int> ref_col;  // the tip displacement u_b[1..3]
  for (std::size_t k = 0; k < ref.names.size(); ++k)
    if (ref.names[k].find(".u_b[") != std::string::npos) ref_col.push_back(static_cast<int>(k));
  if (ref_col.empty())
    throw ModelError(spec.name + ": the reference has no tip displacement (u_b) to compare");
  double peak = 0.0;
  for (const auto& row : ref.rows) {
    double n2 = 0.0;
    for (int c : ref_col) n2 += row[c] * row[c];
    peak = std::max(peak, std::sqrt(n2));
  }
  if (!(peak > 0.0)) throw ModelError(spec.name + ": the reference's tip does not move");

  std::vector<WpVariant> variants;
  auto add_variant = [&](const std::string& label, const std::string& modes, Built built) {
    WpVariant v{label, modes, std::move(built), {}};
    for (int c : ref_col) v.tip.push_back(v.built.dae.find(ref.names[c]));
    variants.push_back(std::move(v));
  };
  if (entries.empty()) {
    add_variant(modal_given ? "as set" : "full beam", "",
                modal_given ? build(a.run.model, a.run.sets) : std::move(full));
  } else {
    for (const std::string& e : entries) {
      const std::string label = e == "0"                  ? std::string("full beam")
                                : e == "qs"               ? std::string("quasi-static")
                                : e.rfind("auto", 0) == 0 ? e
                                                          : e + " modes";
      add_variant(label, e, build(a.run.model, sets_for_modes(full_sets, e)));
    }
  }

  // IDA's atol keeps the model's own ratio atol/rtol (1e-3 for the thesis models: rtol 1e-7,
  // atol 1e-10), so the point at the model's default rtol is exactly what `run` does; the tip
  // moves by tens of mm and its rotations by tenths of a radian, so atol stays below rtol·|y|
  // for every state that matters.
  const double atol_ratio =
      variants[0].built.spec->defaults.atol / variants[0].built.spec->defaults.rtol;
  std::vector<WpPoint> plan;
  const std::vector<double> rtols =
      a.quick ? std::vector<double>{1e-4, 1e-8}
              : std::vector<double>{1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  const std::vector<double> ga_dts =
      a.quick ? std::vector<double>{1e-4, 1e-5}
              : std::vector<double>{1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
  // RK4 from above to below its stability limit h·ω_max ≤ 2√2: 2.57e-5 s on the undamped nelm-5
  // beam (--set zeta=0), 4.8e-6 s with the thesis's Rayleigh damping (its fastest root is real,
  // −5.8e5 1/s; docs/architecture.md), so both limits are crossed
  const std::vector<double> rk_dts =
      a.quick ? std::vector<double>{3e-5, 4e-6}
              : std::vector<double>{4e-5, 3e-5, 2.6e-5, 2e-5, 1e-5, 5e-6, 4e-6, 3e-6};
  for (int v = 0; v < static_cast<int>(variants.size()); ++v) {
    for (double r : rtols) plan.push_back({Method::ida, r, v, {}});
    for (double h : ga_dts) plan.push_back({Method::genalpha, h, v, {}});
    for (double h : rk_dts) plan.push_back({Method::rk4, h, v, {}});
  }

  std::filesystem::create_directories(a.out_dir);
  const std::string csv_path = a.out_dir + "/wp.csv", svg_path = a.out_dir + "/wp.svg";
  std::cout << spec.name << ": work-precision, t = " << base.t_start << " .. " << base.t_end
            << " s, dt_out " << base.dt_out << " s, " << times.size()
            << " outputs; error = max over the outputs of |u_b - u_b,ref| / max |u_b,ref| (peak "
            << sig(peak)
            << " m), against the exact modal solution of the full FE beam; wall time the median "
               "of "
            << a.repeat << " runs (1 when the first takes over " << kRepeatLimit << " s); budget "
            << sig(budget) << " s per run\n";
  for (const WpVariant& v : variants) {
    std::cout << "  " << v.label << ": " << v.built.dae.size() << " unknowns for the solver";
    for (const std::string& note : v.built.dae.structure().notes) std::cout << "; " << note;
    std::cout << "\n";
  }
  const bool several = variants.size() > 1;
  std::cout << std::left << std::setw(9) << "method" << std::right << std::setw(9) << "param";
  if (several) std::cout << std::setw(12) << "modes";
  std::cout << std::setw(5) << "reps" << std::setw(10) << "wall [s]" << std::setw(9) << "steps"
            << std::setw(10) << "residuals" << std::setw(8) << "Jacs" << std::setw(8) << "setups"
            << std::setw(9) << "out res" << std::setw(8) << "out Jac" << std::setw(11) << "error"
            << "  status\n";

  std::vector<std::vector<double>> tip;  // per output of the first repetition
  for (std::size_t i = 0; i < plan.size(); ++i) {
    WpPoint& p = plan[i];
    const WpVariant& variant = variants[static_cast<std::size_t>(p.variant)];
    SolverOptions o = base;
    o.method = p.method;
    if (p.method == Method::ida) {
      o.rtol = p.parameter;
      o.atol = p.parameter * atol_ratio;
    } else {
      o.dt = p.parameter;
      o.max_steps = 1000000000;  // the budget bounds these runs
    }
    // the time predicted from this method's ok runs before: ∝ 1/dt at a fixed step, and IDA's
    // growth from the last two rtols continued
    double predicted = NAN;
    std::vector<const WpPoint*> done;
    for (std::size_t j = 0; j < i; ++j)
      if (plan[j].method == p.method && plan[j].variant == p.variant && plan[j].result.ok())
        done.push_back(&plan[j]);
    if (!done.empty() && p.method != Method::ida)
      predicted = done.back()->result.wall * done.back()->parameter / p.parameter;
    if (done.size() >= 2 && p.method == Method::ida)
      predicted = done.back()->result.wall *
                  std::max(1.0, done.back()->result.wall / done[done.size() - 2]->result.wall);
    if (predicted > budget) {
      p.result.status = "skipped: budget (predicted " + sig(predicted, 3) + " s)";
    } else {
      tip.clear();
      p.result = timed_runs(variant.built.dae, o, a.repeat, budget,
                            [&](double, const double* y, const double*) {
                              std::vector<double> u;
                              for (int v : variant.tip) u.push_back(y[v]);
                              tip.push_back(std::move(u));
                            });
      if (p.result.ok() && tip.size() == ref.rows.size()) {
        double worst = 0.0;
        for (std::size_t k = 0; k < tip.size(); ++k) {
          double d2 = 0.0;
          for (std::size_t c = 0; c < ref_col.size(); ++c) {
            const double d = tip[k][c] - ref.rows[k][ref_col[c]];
            d2 += d * d;
          }
          worst = std::max(worst, std::sqrt(d2));
        }
        p.error = worst / peak;
      } else if (p.result.ok()) {
        p.result.status = "failed: " + std::to_string(tip.size()) + " outputs, the reference has " +
                          std::to_string(ref.rows.size());
      }
    }
    const Timed& r = p.result;
    std::cout << std::left << std::setw(9) << method_name(p.method) << std::right << std::setw(9)
              << sig(p.parameter, 3);
    if (several) std::cout << std::setw(12) << variant.label;
    std::cout << std::setw(5) << r.repetitions << std::setw(10) << sig(r.wall, 3);
    if (r.ok()) {
      std::cout << std::setw(9) << r.stats.steps << std::setw(10) << r.stats.residual_evals
                << std::setw(8) << r.stats.jacobian_evals << std::setw(8) << r.stats.linear_setups
                << std::setw(9) << r.stats.output_residual_evals << std::setw(8)
                << r.stats.output_jacobian_evals << std::setw(11) << sig(p.error, 3);
    } else {
      std::cout << std::setw(9 + 10 + 8 + 8 + 9 + 8 + 11) << "";
    }
    std::cout << "  " << r.status << std::endl;
  }

  std::ostringstream csv;
  csv << "method,parameter_name,parameter,atol,modes,solver_unknowns,status,repetitions,wall_s,"
         "cpu_s,"
      << kStatsHeader << ",last_step,max_tip_error_over_peak\n";
  for (const WpPoint& p : plan) {
    const Timed& r = p.result;
    const WpVariant& v = variants[static_cast<std::size_t>(p.variant)];
    const bool ida = p.method == Method::ida;
    csv << method_name(p.method) << "," << (ida ? "rtol" : "dt") << "," << sig(p.parameter, 6)
        << "," << (ida ? sig(p.parameter * atol_ratio, 6) : "") << "," << csv_field(v.label) << ","
        << v.built.dae.size() << "," << csv_field(r.status) << "," << r.repetitions << ","
        << sig(r.wall, 6) << "," << sig(r.cpu, 6) << "," << stats_fields(r) << ","
        << (r.ok() ? sig(r.stats.last_step, 6) : "") << "," << sig(p.error, 6) << "\n";
  }
  write_output_file(csv_path, csv.str());
  std::cout << "wrote " << csv_path << " (" << plan.size() << " runs)\n";

  LogLogChart chart;
  chart.svg = svg_path;
  chart.title = spec.name + ": work-precision, t_end " + sig(base.t_end) +
                " s, against the exact modal solution of the full beam";
  chart.xlabel = "wall time [s], median";
  chart.ylabel = "max tip error / peak tip displacement";
  chart.marks_title = "failed (at its time to failure)";
  for (int vi = 0; vi < static_cast<int>(variants.size()); ++vi) {
    const std::string suffix = several ? ", " + variants[static_cast<std::size_t>(vi)].label : "";
    for (Method m : {Method::ida, Method::genalpha, Method::rk4}) {
      ScatterSeries s;
      s.title = std::string(method_name(m)) + (m == Method::ida ? " (rtol)" : " (dt)") + suffix;
      if (several) {  // one colour per build, one point type and dash per method
        s.color = vi + 1;
        s.point = m == Method::ida ? 7 : m == Method::genalpha ? 5 : 9;
        s.dash = m == Method::ida ? 0 : m == Method::genalpha ? 2 : 3;
      }
      for (const WpPoint& p : plan) {
        if (p.method != m || p.variant != vi) continue;
        if (p.result.ok()) {
          s.x.push_back(p.result.wall);
          s.y.push_back(p.error);
          // with several builds only IDA's points are labelled, or the labels would overprint
          if (!several || m == Method::ida) s.labels.push_back(sig(p.parameter, 2));
        } else if (p.result.status.rfind("failed", 0) == 0) {
          chart.marks.push_back({p.result.wall, std::string(method_name(m)) + " " +
                                                    (m == Method::ida ? "rtol " : "dt ") +
                                                    sig(p.parameter, 2) + suffix});
        }
      }
      if (!s.x.empty() || !several) chart.series.push_back(s);
    }
  }
  write_chart(chart, svg_path);
  return 0;
}

int bench_scaling(const StudyArgs& a) {
  const double budget = checked_budget(a);
  struct Family {
    std::string model, size_name;
    std::vector<std::string> sets;
    std::vector<int> sizes;
  };
  // ForceXZTorqueXZ with the material's damping (the thesis's Rayleigh damping is relative to
  // frame_a), and BeamChain at its defaults (nelm 5 per beam, material damping)
  std::vector<Family> families = {
      {"ForceXZTorqueXZ", "nelm", {"material_damping=1"}, {5, 10, 20, 40, 80, 160, 320, 640}},
      {"BeamChain", "k", {}, {1, 2, 5, 10, 20, 50, 100, 200}}};
  if (a.quick) {
    families[0].sizes = {5, 10};
    families[1].sizes = {1, 2};
  }
  // One span for every size of a family: a step load's start-up transient dominates short runs
  // (IDA takes about 400 steps in the first 5 ms of ForceXZTorqueXZ), so a t_end that shrank
  // with the size would compare different mixes of start-up and oscillation. 0.1 s holds the
  // start and four periods of the first bending mode; the largest sizes then take seconds.
  double span = a.quick ? 0.005 : 0.1;
  if (!a.run.t_end.empty())
    span = number_option("--t-end", a.run.t_end, "a positive finite number of seconds",
                         positive_finite);
  struct Row {
    std::string family, size_name;
    int n = 0, unknowns = 0;
    double t_end = NAN, per_second = NAN;
    Timed result;
  };
  std::vector<Row> rows;
  std::filesystem::create_directories(a.out_dir);
  const std::string csv_path = a.out_dir + "/scaling.csv", svg_path = a.out_dir + "/scaling.svg";
  std::cout << "scaling: CPU time per simulated second (process CPU time, std::clock: less "
               "disturbed by other work on a shared machine than wall time), IDA at rtol 1e-6 "
               "and the model's atol, dt_out 1e-2 s, t_end "
            << span << " s for every size; median of " << a.repeat << " runs; budget "
            << sig(budget) << " s per run\n";
  std::cout << std::left << std::setw(17) << "model" << std::right << std::setw(6) << "n"
            << std::setw(10) << "unknowns" << std::setw(9) << "t_end" << std::setw(5) << "reps"
            << std::setw(10) << "cpu [s]" << std::setw(9) << "steps" << std::setw(8) << "Jacs"
            << std::setw(13) << "cpu/sim s"
            << "  status\n";
  for (const Family& f : families) {
    bool over = false;
    std::vector<std::size_t> done;  // this family's ok rows
    for (int n : f.sizes) {
      Row row{f.model, f.size_name, n, 0, NAN, NAN, {}};
      std::vector<std::string> sets = f.sets;
      sets.push_back(f.size_name + "=" + std::to_string(n));
      for (const std::string& s : a.run.sets) sets.push_back(s);
      RunArgs ra;
      ra.rtol = "1e-6";
      ra.dt_out = "1e-2";
      if (over) {
        row.result.status = "skipped: budget (a smaller size was over)";
      } else {
        Built b = build(f.model, sets);
        row.unknowns = b.dae.full_size();  // the model's, as before the reduction
        SolverOptions o = solver_options(*b.spec, ra);
        o.t_end = o.t_start + span;
        row.t_end = span;
        // the cost predicted from the two sizes before, its growth continued
        double predicted = NAN;
        if (done.size() >= 2) {
          const Row& p = rows[done[done.size() - 1]];
          const Row& q = rows[done[done.size() - 2]];
          const double slope = std::log(p.result.cpu / q.result.cpu) / std::log(double(p.n) / q.n);
          predicted = p.result.cpu * std::pow(double(n) / p.n, std::max(1.0, slope));
        }
        if (predicted > budget)
          row.result.status = "skipped: budget (predicted " + sig(predicted, 3) + " s)";
        else
          row.result = timed_runs(b.dae, o, a.repeat, budget, {});
      }
      if (row.result.ok()) row.per_second = row.result.cpu / row.t_end;
      if (row.result.status.rfind("skipped: budget", 0) == 0) over = true;
      const Timed& r = row.result;
      std::cout << std::left << std::setw(17) << f.model << std::right << std::setw(6) << n
                << std::setw(10) << row.unknowns << std::setw(9) << sig(row.t_end, 3)
                << std::setw(5) << r.repetitions << std::setw(10) << sig(r.cpu, 3) << std::setw(9)
                << (r.ok() ? std::to_string(r.stats.steps) : "") << std::setw(8)
                << (r.ok() ? std::to_string(r.stats.jacobian_evals) : "") << std::setw(13)
                << sig(row.per_second, 4) << "  " << r.status << std::endl;
      rows.push_back(row);
      if (row.result.ok()) done.push_back(rows.size() - 1);
    }
  }

  std::ostringstream csv;
  csv << "model,size_name,n,unknowns,status,t_end,repetitions,cpu_s,wall_s,cpu_per_simulated_s,"
      << kStatsHeader << "\n";
  for (const Row& r : rows)
    csv << r.family << "," << r.size_name << "," << r.n << ","
        << (r.unknowns ? std::to_string(r.unknowns) : "") << "," << csv_field(r.result.status)
        << "," << sig(r.t_end, 6) << "," << r.result.repetitions << "," << sig(r.result.cpu, 6)
        << "," << sig(r.result.wall, 6) << "," << sig(r.per_second, 6) << ","
        << stats_fields(r.result) << "\n";
  write_output_file(csv_path, csv.str());
  std::cout << "wrote " << csv_path << " (" << rows.size() << " runs)\n";

  LogLogChart chart;
  chart.svg = svg_path;
  chart.title = "cost per simulated second against size (IDA, rtol 1e-6)";
  chart.xlabel = "n: elements (ForceXZTorqueXZ nelm) or beams (BeamChain k)";
  chart.ylabel = "CPU time per simulated second [s/s]";
  chart.marks_title = "over budget or failed";
  for (const Family& f : families) {
    ScatterSeries s, fit;
    s.title = f.model + " (" + f.size_name + ")";
    for (const Row& r : rows) {
      if (r.family != f.model) continue;
      if (r.result.ok()) {
        s.x.push_back(r.n);
        s.y.push_back(r.per_second);
      } else {
        chart.marks.push_back(
            {double(r.n), f.model + " " + f.size_name + " " + std::to_string(r.n)});
      }
    }
    int used = 0;
    const double slope = loglog_slope(s.x, s.y, used);
    std::cout << f.model << ": cost ~ " << f.size_name << "^"
              << (used >= 2 ? sig(slope, 3) : std::string("? (fewer than 2 ok sizes)"))
              << " (least squares on log cost against log " << f.size_name << ", " << used
              << " points)\n";
    chart.series.push_back(s);
    if (used >= 2) {
      // the fitted line through the points' centre of gravity in log-log
      double lx = 0, ly = 0;
      for (std::size_t i = 0; i < s.x.size(); ++i) lx += std::log(s.x[i]), ly += std::log(s.y[i]);
      lx /= used, ly /= used;
      for (double x : {s.x.front(), s.x.back()}) {
        fit.x.push_back(x);
        fit.y.push_back(std::exp(ly + slope * (std::log(x) - lx)));
      }
      fit.title = "fit: slope " + sig(slope, 3);
      fit.dashed = true;
      chart.series.push_back(fit);
    }
  }
  write_chart(chart, svg_path);
  return 0;
}

}  // namespace flexframe::cli
