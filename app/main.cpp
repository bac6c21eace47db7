// app/main.cpp — the `flexframe` command line: list, params, run, structure, static, reference,
// thesis.
//
// Exit codes (docs/errors.md): 0 done; 1 an internal error; 2 bad input (options, parameters,
// model); 3 the solver failed; 4 a result could not be written; 5 out of memory; 128 + signal
// when interrupted (130 for SIGINT, 143 for SIGTERM).
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <new>
#include <optional>
#include <set>

#include "app/plot.hpp"
#include "core/assembler.hpp"
#include "core/csv_writer.hpp"
#include "core/errors.hpp"
#include "core/text.hpp"
#include "models/bare_ode.hpp"
#include "models/modal_reference.hpp"
#include "models/registry.hpp"
#include "models/thesis_report.hpp"
#include "solver/ida_solver.hpp"

namespace ff = flexframe;

namespace {

enum Exit : int {
  kDone = 0,
  kInternalError = 1,
  kInputError = 2,
  kSolverFailure = 3,
  kWriteFailure = 4,
  kOutOfMemory = 5,
};

/// The exit code for an error (docs/errors.md).
int exit_code(const std::exception& e) {
  if (dynamic_cast<const ff::SolverError*>(&e)) return kSolverFailure;
  if (dynamic_cast<const ff::WriteError*>(&e) ||
      dynamic_cast<const std::filesystem::filesystem_error*>(&e))
    return kWriteFailure;
  if (dynamic_cast<const ff::ParameterError*>(&e) || dynamic_cast<const ff::ModelError*>(&e))
    return kInputError;
  return kInternalError;
}

/// Set by the SIGINT/SIGTERM handler; the solver polls it and stops the run.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

/// What the program is doing, for the out-of-memory message.
std::string g_stage = "starting";

/// A memory limit in words: "1.5 GiB".
std::string gib(double bytes) {
  std::ostringstream s;
  s << std::setprecision(3) << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB";
  return s.str();
}

std::string memory_limits() {
  std::string s;
  for (auto [res, name] : {std::pair{RLIMIT_AS, "address space (ulimit -v)"},
                           std::pair{RLIMIT_DATA, "data (ulimit -d)"}}) {
    rlimit r{};
    if (getrlimit(res, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      s += gib(static_cast<double>(r.rlim_cur)) + " " + name + ", ";
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return s + gib(static_cast<double>(pages) * static_cast<double>(page)) + " physical memory";
}

/// A number option given on the command line, checked against its rule in one line:
/// "--t-end must be a positive finite number of seconds, got nan".
double number_option(const std::string& flag, const std::string& text, const std::string& rule,
                     bool (*ok)(double)) {
  double v = 0.0;
  std::string why;
  if (!ff::parse_number(text, v, why))
    throw ff::ParameterError(flag + " must be " + rule + ", got '" + text + "' (" + why + ")");
  if (!ok(v)) throw ff::ParameterError(flag + " must be " + rule + ", got " + text);
  return v;
}

bool positive_finite(double v) {
  return v > 0.0 && std::isfinite(v);
}
bool finite(double v) {
  return std::isfinite(v);
}
bool whole_count(double v) {
  return v >= 1.0 && v <= 1e15 && v == std::floor(v);
}

/// "NAME=VALUE" -> {NAME, VALUE}.
std::vector<std::pair<std::string, double>> parse_sets(const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ff::ParameterError("--set '" + s + "': expected NAME=VALUE");
    const std::string value = s.substr(eq + 1);
    double v = 0.0;
    std::string why;
    if (!ff::parse_number(value, v, why))
      throw ff::ParameterError("--set " + s.substr(0, eq) + ": VALUE '" + value + "' " + why);
    out.emplace_back(s.substr(0, eq), v);
  }
  return out;
}

struct Built {
  const ff::ModelSpec* spec;
  std::unique_ptr<ff::Model> model;
  ff::Dae dae;
};

Built build(const std::string& name, const std::vector<std::string>& sets) {
  const ff::ModelSpec& spec = ff::find_model(name);
  std::string given;
  for (const std::string& s : sets) given += " " + s;
  const std::string what = spec.name + (given.empty() ? "" : " (" + given.substr(1) + ")");
  g_stage = "building " + what;
  auto model = ff::build_model(spec, ff::resolve_params(spec, parse_sets(sets)));
  g_stage = "assembling " + what;
  ff::Dae dae = ff::assemble(*model, spec.name);
  g_stage = "solving " + what + ", " + std::to_string(dae.size()) + " unknowns";
  return {&spec, std::move(model), std::move(dae)};
}

int list_models() {
  std::size_t width = 0;
  for (const ff::ModelSpec& m : ff::models()) width = std::max(width, m.name.size());
  for (const ff::ModelSpec& m : ff::models())
    std::cout << std::left << std::setw(static_cast<int>(width + 2)) << m.name << m.description
              << "\n";
  return kDone;
}

int show_params(const std::string& name) {
  const ff::ModelSpec& spec = ff::find_model(name);
  std::cout << spec.name << ": " << spec.description << "\n";
  if (spec.params.empty()) std::cout << "  (no parameters)\n";
  std::size_t w_name = 4, w_value = 7, w_unit = 4, w_range = 5;
  for (const ff::ParamSpec& p : spec.params) {
    w_name = std::max(w_name, p.name.size());
    w_value = std::max(w_value, ff::exact_text(p.value).size());
    w_unit = std::max(w_unit, p.unit.size());
    w_range = std::max(w_range, p.range.interval().size());
  }
  auto line = [&](const std::string& n, const std::string& v, const std::string& u,
                  const std::string& r, const std::string& doc) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(w_name + 2)) << n
              << std::setw(static_cast<int>(w_value + 2)) << v
              << std::setw(static_cast<int>(w_unit + 2)) << u
              << std::setw(static_cast<int>(w_range + 2)) << r << doc << "\n";
  };
  if (!spec.params.empty()) line("name", "default", "unit", "range", "meaning");
  for (const ff::ParamSpec& p : spec.params)
    line(p.name, ff::exact_text(p.value), p.unit, p.range.interval(), p.doc);
  const ff::SolverOptions& d = spec.defaults;
  std::cout << "defaults: --t-end " << ff::exact_text(d.t_end) << " --dt-out "
            << ff::exact_text(d.dt_out) << " --rtol " << ff::exact_text(d.rtol) << " --atol "
            << ff::exact_text(d.atol) << "\n";
  return kDone;
}

/// Glob match with '*' (any run of characters) and '?' (one character), in O(|p|·|s|) at worst:
/// on a mismatch only the last '*' backtracks.
bool glob(const std::string& p, const std::string& s) {
  std::size_t i = 0, j = 0, star = std::string::npos, resume = 0;
  while (j < s.size()) {
    if (i < p.size() && (p[i] == '?' || p[i] == s[j])) {
      ++i, ++j;
    } else if (i < p.size() && p[i] == '*') {
      star = i++;
      resume = j;
    } else if (star != std::string::npos) {
      i = star + 1;
      j = ++resume;
    } else {
      return false;
    }
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

/// The outputs whose names match one of `patterns` (all of them when there are none).
std::pair<std::vector<std::string>, std::vector<int>> select_outputs(
    const ff::Dae& dae, const std::vector<std::string>& patterns) {
  std::vector<std::string> names;
  std::vector<int> vars;
  std::vector<bool> used(patterns.size(), false);
  for (std::size_t k = 0; k < dae.output_names().size(); ++k) {
    const std::string& n = dae.output_names()[k];
    bool keep = patterns.empty();
    for (std::size_t p = 0; p < patterns.size(); ++p)
      if (glob(patterns[p], n)) keep = used[p] = true;
    if (!keep) continue;
    names.push_back(n);
    vars.push_back(dae.output_variables()[k]);
  }
  for (std::size_t p = 0; p < patterns.size(); ++p) {
    if (used[p]) continue;
    // examples from this model: its first output and its last frame position
    const auto& all = dae.output_names();
    std::string examples = all.empty() ? std::string("(none)") : all.front();
    for (auto n = all.rbegin(); n != all.rend(); ++n)
      if (n->find(".r_0[1]") != std::string::npos) {
        if (*n != examples) examples += ", " + *n;
        break;
      }
    const std::string comma = patterns[p].find(',') != std::string::npos
                                  ? "; patterns are separated by spaces, not commas"
                                  : "";
    throw ff::ParameterError("--vars '" + patterns[p] + "': matches no variable" + comma +
                             "; names in this model look like " + examples +
                             " ('*' matches any run of characters)");
  }
  return {names, vars};
}

/// Prints each component's validity warning (Component::check_solution) on stderr once per
/// component and run: at the first solution that raises it.
class ValidityWarnings {
 public:
  explicit ValidityWarnings(const ff::Dae& dae) : dae_(dae), ws_(dae.make_workspace()) {}
  /// Checks the solution y, at time t of a run (or a static solution: no time).
  void check(const double* y, std::optional<double> t = std::nullopt) {
    found_.clear();
    dae_.check_solution(y, ws_, found_);
    for (const auto& [component, text] : found_)
      if (warned_.insert(component).second)
        std::cerr << "warning: " << text
                  << (t ? " (first at t = " + ff::exact_text(*t) + " s)" : std::string()) << "\n";
  }

 private:
  const ff::Dae& dae_;
  ff::Dae::Workspace ws_;
  std::vector<std::pair<const ff::Component*, std::string>> found_;
  std::set<const ff::Component*> warned_;
};

/// The options of `run`, as given (empty when not given): checked once, in run().
struct RunArgs {
  std::string model, out;
  std::vector<std::string> sets, vars;
  std::string t_end, dt_out, rtol, atol, max_step, max_steps, max_rows;
  std::string method, dt, rho_inf;
};

/// The defaults of `spec` with the options given on the command line.
ff::SolverOptions solver_options(const ff::ModelSpec& spec, const RunArgs& a) {
  ff::SolverOptions o = spec.defaults;
  const std::string seconds = "a positive finite number of seconds";
  if (!a.t_end.empty()) o.t_end = number_option("--t-end", a.t_end, seconds, positive_finite);
  if (!a.dt_out.empty()) o.dt_out = number_option("--dt-out", a.dt_out, seconds, positive_finite);
  if (!a.rtol.empty())
    o.rtol = number_option("--rtol", a.rtol, "a positive finite number", positive_finite);
  if (!a.atol.empty())
    o.atol = number_option("--atol", a.atol, "a positive finite number", positive_finite);
  if (!a.max_step.empty())
    o.max_step = number_option("--max-step", a.max_step, seconds, positive_finite);
  const std::string count = "a whole number from 1 to 1e15";
  if (!a.max_steps.empty())
    o.max_steps = static_cast<long>(number_option("--max-steps", a.max_steps, count, whole_count));
  if (!a.max_rows.empty())
    o.max_outputs = static_cast<long>(number_option("--max-rows", a.max_rows, count, whole_count));
  if (!a.method.empty()) {
    if (a.method == "ida") {
      o.method = ff::Method::ida;
    } else if (a.method == "genalpha") {
      o.method = ff::Method::genalpha;
    } else if (a.method == "rk4") {
      o.method = ff::Method::rk4;
    } else {
      throw ff::ParameterError("--method must be ida, genalpha or rk4, got '" + a.method + "'");
    }
  }
  if (!a.dt.empty()) o.dt = number_option("--dt", a.dt, seconds, positive_finite);
  if (!a.rho_inf.empty())
    o.rho_inf = number_option("--rho-inf", a.rho_inf, "a number from 0 to 1", finite);
  // the ranges (rtol in [1e-14, 0.1]) and the rules that join options (the output rows)
  ff::check_solver_options(o);
  return o;
}

int run(const RunArgs& a) {
  Built b = build(a.model, a.sets);
  const ff::SolverOptions defaults = solver_options(*b.spec, a);
  const std::string path = a.out.empty() ? b.spec->name + ".csv" : a.out;
  auto [names, columns] = select_outputs(b.dae, a.vars);
  ff::SolverOptions o = defaults;
  o.stop_request = &g_signal;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ff::CsvWriter csv(path, names, columns);
  ValidityWarnings warnings(b.dae);
  std::cout << b.spec->name << ": " << b.dae.size() << " unknowns, "
            << b.dae.structure().states.size() << " states, t = " << o.t_start << " .. " << o.t_end
            << " s, ";
  if (o.method == ff::Method::ida) {
    std::cout << "rtol " << o.rtol << ", atol " << o.atol << std::endl;
  } else {
    std::cout << ff::method_name(o.method) << ", dt " << o.dt << " s";
    if (o.method == ff::Method::genalpha) std::cout << ", rho_inf " << o.rho_inf;
    std::cout << std::endl;
  }
  const auto start = std::chrono::steady_clock::now();
  ff::SolverStats stats;
  try {
    stats = ff::simulate(b.dae, o, [&](double t, const double* y, const double*) {
      csv.row(t, y);
      warnings.check(y, t);
    });
  } catch (const ff::SolverError&) {
    // the writer's destructor closes the file: it keeps every row, under a name that says so
    if (csv.rows() > 0)
      std::cerr << "kept " << csv.rows() << (csv.rows() == 1 ? " row" : " rows")
                << " up to the failure in " << csv.writing_path()
                << (csv.writing_path() != path ? " (" + path + " is left as it was)" : "") << "\n";
    throw;
  }
  csv.commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << path << " (" << csv.rows() << " rows, " << names.size() + 1
            << " columns)\n";
  std::cout << stats.to_text() << "\n";
  std::cout << "wall time " << std::setprecision(4) << wall << " s (assembly excluded)\n";
  return kDone;
}

int structure(const std::string& name, const std::vector<std::string>& sets) {
  Built b = build(name, sets);
  std::cout << b.dae.structure().to_text();
  return kDone;
}

/// The options of `static`, as given.
struct StaticArgs {
  std::string model, time, out;
  std::vector<std::string> sets, vars;
};

int solve_static(const StaticArgs& a) {
  const double time =
      a.time.empty() ? 0.0 : number_option("--time", a.time, "a finite number of seconds", finite);
  Built b = build(a.model, a.sets);
  // the columns of `run`: one row at t = time
  std::unique_ptr<ff::CsvWriter> csv;
  if (!a.out.empty()) {
    auto [names, columns] = select_outputs(b.dae, a.vars);
    csv = std::make_unique<ff::CsvWriter>(a.out, names, columns);
  } else if (!a.vars.empty()) {
    throw ff::ParameterError("--vars selects the columns of --out FILE.csv; give --out too");
  }
  ff::StaticOptions so;
  so.time = time;
  const ff::StaticResult r = ff::solve_static(b.dae, so);
  std::cout << b.spec->name << ": static equilibrium at t = " << time << " s after "
            << r.pseudo_steps << " pseudo-time steps (" << r.newton_iterations
            << " Newton iterations), max residual " << r.residual_norm << "\n";
  ValidityWarnings(b.dae).check(r.y.data());
  for (int i = 0; i < b.dae.size(); ++i)
    if (b.dae.differential()[i])
      std::cout << "  " << b.dae.variable_names()[i] << " = " << std::setprecision(12) << r.y[i]
                << "\n";
  if (csv) {
    csv->row(time, r.y.data());
    csv->commit();
    std::cout << "wrote " << a.out << "\n";
  }
  return kDone;
}

/// The options of `reference`, as given.
struct ReferenceArgs {
  std::string model, out, t_end, dt_out;
  std::vector<std::string> sets;
};

/// The exact modal solution of a clamped-beam scene (models/modal_reference.hpp), on the output
/// grid of `run` and with its column names.
int reference(const ReferenceArgs& a) {
  Built b = build(a.model, a.sets);
  RunArgs ra;
  ra.t_end = a.t_end;
  ra.dt_out = a.dt_out;
  const ff::SolverOptions o = solver_options(*b.spec, ra);
  const std::string path = a.out.empty() ? b.spec->name + ".reference.csv" : a.out;
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double> times = ff::output_times(o.t_start, o.t_end, o.dt_out);
  const ff::ModalReference ref(*b.model, b.dae, o.t_start);
  ref.check_inputs(times);
  std::cout << ref.describe() << std::endl;
  std::vector<int> columns(ref.names().size());
  for (std::size_t k = 0; k < columns.size(); ++k) columns[k] = static_cast<int>(k);
  ff::CsvWriter csv(path, ref.names(), columns);
  std::vector<double> row(columns.size());
  for (double t : times) {
    ref.evaluate(t, row.data());
    csv.row(t, row.data());
  }
  csv.commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << path << " (" << csv.rows() << " rows, " << columns.size() + 1
            << " columns)\n";
  std::cout << "wall time " << std::setprecision(4) << wall << " s (assembly excluded)\n";
  return kDone;
}

/// The options of `bench overhead`, as given.
struct OverheadArgs {
  RunArgs run;
  int repeat = 3;
};

/// The median of a few timings (they are noisy on a shared machine).
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// The model against the bare linear ODE of its own beam (models/bare_ode.hpp): the same solver
/// options and output grid, run in turn `repeat` times in this process; prints the CPU times,
/// their ratio and how far the two q histories are apart.
int bench_overhead(const OverheadArgs& a) {
  if (a.repeat < 1 || a.repeat > 100)
    throw ff::ParameterError("--repeat must be a whole number from 1 to 100, got " +
                             std::to_string(a.repeat));
  Built b = build(a.run.model, a.run.sets);
  const ff::SolverOptions o = solver_options(*b.spec, a.run);
  const std::unique_ptr<ff::Model> bare_model = ff::bare_linear_ode(*b.model, b.dae);
  const ff::Dae bare = ff::assemble(*bare_model, b.spec->name + " (bare ODE)");
  // the columns both have: the beam's q[i]
  std::vector<std::pair<int, int>> q;  // (model variable, bare variable)
  for (const std::string& name : bare.variable_names())
    if (name.find(".q[") != std::string::npos) q.emplace_back(b.dae.find(name), bare.find(name));
  struct Timed {
    ff::SolverStats stats;
    std::vector<double> cpu;
    std::vector<std::vector<double>> q;  // per output, of the first run
  };
  auto time_runs = [&](const ff::Dae& dae, bool is_model) {
    Timed r;
    for (int k = 0; k < a.repeat; ++k) {
      const std::clock_t start = std::clock();
      r.stats = ff::simulate(dae, o, [&](double, const double* y, const double*) {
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
  std::cout << b.spec->name << ": " << b.dae.size() << " unknowns against the bare ODE's "
            << bare.size() << "; t = " << o.t_start << " .. " << o.t_end << " s, dt_out "
            << o.dt_out << " s, " << ff::method_name(o.method) << ", rtol " << o.rtol << ", atol "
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
  return kDone;
}

/// Figures like the thesis's 10–19, from the CSV files of `flexframe thesis`.
void plot_thesis(const std::string& dir) {
  const std::vector<ff::PlotSeries> u = {
      {"beam.u_b[1]", "u_x"}, {"beam.u_b[2]", "u_y"}, {"beam.u_b[3]", "u_z"}};
  const std::vector<ff::PlotSeries> th = {
      {"beam.theta_b[1]", "rot_x"}, {"beam.theta_b[2]", "rot_y"}, {"beam.theta_b[3]", "rot_z"}};
  auto one = [](const char* c, const char* t) { return std::vector<ff::PlotSeries>{{c, t}}; };
  std::vector<ff::Figure> figs;
  auto add = [&](const std::string& model, const std::string& fig, const std::string& title,
                 const std::string& ylabel, const std::vector<ff::PlotSeries>& s) {
    figs.push_back({dir + "/" + model + ".csv", dir + "/" + fig + ".svg", title, ylabel, s});
  };
  add("ForceXZTorqueXZ", "fig10_ForceXZTorqueXZ_translation",
      "ForceXZTorqueXZ: frame_b relative to frame_a", "displacement [m]", u);
  add("ForceXZTorqueXZ", "fig10_ForceXZTorqueXZ_rotation", "ForceXZTorqueXZ: frame_b rotation",
      "rotation [rad]", th);
  add("ForceYGTorqueY", "fig11_ForceYGTorqueY_translation",
      "ForceYGTorqueY: frame_b relative to frame_a", "displacement [m]", u);
  add("ForceYGTorqueY", "fig11_ForceYGTorqueY_rotation", "ForceYGTorqueY: frame_b rotation",
      "rotation [rad]", th);
  const char* dirs[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    const std::string m = std::string("Translation") + dirs[i];
    const std::string k = std::to_string(i + 1);
    add(m, "fig" + std::to_string(12 + 2 * i) + "_" + m + "_local",
        m + ": local displacement of frame_b", "displacement [m]", u);
    add(m, "fig" + std::to_string(13 + 2 * i) + "_" + m + "_global",
        m + ": world motion of frame_b", "position [m]",
        one(("beam.frame_b.r_0[" + k + "]").c_str(), ("r_0[" + k + "]").c_str()));
  }
  add("ReactionForces", "fig18_ReactionForces", "ReactionForces: cut force on the beam at frame_a",
      "force [N]",
      {{"beam.frame_a.f[1]", "f_x"}, {"beam.frame_a.f[2]", "f_y"}, {"beam.frame_a.f[3]", "f_z"}});
  add("ReactionTorques", "fig19_ReactionTorques",
      "ReactionTorques: cut torque on the beam at frame_a", "torque [N.m]",
      {{"beam.frame_a.t[1]", "t_x"}, {"beam.frame_a.t[2]", "t_y"}, {"beam.frame_a.t[3]", "t_z"}});
  int drawn = 0;
  for (const auto& f : figs) {
    const std::string err = ff::plot(f);
    if (err.empty())
      ++drawn;
    else
      std::cerr << "warning: no plot: " << err << "\n";
  }
  std::cout << drawn << " SVG figures in " << dir << "/\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flexframe: equation-based multibody models with flexible beams"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "flexframe " FLEXFRAME_VERSION);

  app.add_subcommand("list", "list the registered models");

  std::string model;
  auto* params = app.add_subcommand("params", "list a model's parameters with defaults and units");
  params->add_option("MODEL", model, "model name (see `flexframe list`)")->required();

  RunArgs ra;
  auto* run_cmd = app.add_subcommand("run", "simulate a model and write its trajectory as CSV");
  run_cmd->add_option("MODEL", ra.model, "model name")->required();
  run_cmd->add_option("--t-end", ra.t_end, "end time [s]");
  run_cmd->add_option("--dt-out", ra.dt_out, "output interval [s]");
  run_cmd->add_option("--rtol", ra.rtol, "relative tolerance, 1e-14 to 0.1");
  run_cmd->add_option("--atol", ra.atol, "absolute tolerance");
  run_cmd->add_option("--max-step", ra.max_step, "largest step [s]");
  run_cmd->add_option("--method", ra.method,
                      "integrator: ida (variable-step BDF with error control, the default), "
                      "genalpha (generalized-alpha, fixed step --dt, damps modes above 1/dt by "
                      "--rho-inf) or rk4 (explicit, fixed step, stable only below about "
                      "2.8/omega_max)");
  run_cmd->add_option("--dt", ra.dt,
                      "step of genalpha and rk4 [s], at most --dt-out (1e-4); each output "
                      "interval takes the fewest equal steps of at most this");
  run_cmd->add_option("--rho-inf", ra.rho_inf,
                      "genalpha's spectral radius at infinity, 0 to 1 (0.9): 1 damps nothing, 0 "
                      "removes the highest modes within a step");
  run_cmd->add_option("--set", ra.sets, "parameter NAME=VALUE (see `flexframe params MODEL`)");
  run_cmd->add_option("--max-steps", ra.max_steps, "steps allowed in the whole run (1000000)");
  run_cmd->add_option("--max-rows", ra.max_rows, "output rows allowed (10000000)");
  run_cmd->add_option("--vars", ra.vars,
                      "record only variables matching these patterns ('*' wildcard), e.g. "
                      "'rev.*' 'body.frame_a.r_0[*]'");
  run_cmd->add_option("--out", ra.out,
                      "CSV file (default MODEL.csv); written as FILE.incomplete.csv until the "
                      "run ends");

  std::vector<std::string> sets;
  auto* structure_cmd =
      app.add_subcommand("structure", "unknowns, equations, states, roots, BLT blocks, index");
  structure_cmd->add_option("MODEL", model, "model name")->required();
  structure_cmd->add_option("--set", sets, "parameter NAME=VALUE");

  StaticArgs sa;
  auto* static_cmd = app.add_subcommand("static", "static equilibrium: where does it settle");
  static_cmd->add_option("MODEL", sa.model, "model name")->required();
  static_cmd->add_option("--set", sa.sets, "parameter NAME=VALUE");
  static_cmd->add_option("--time", sa.time, "time at which loads are evaluated [s] (0)");
  static_cmd->add_option("--vars", sa.vars, "write only variables matching these patterns");
  static_cmd->add_option("--out", sa.out,
                         "also write the equilibrium as one CSV row with the columns of `run`");

  ReferenceArgs rfa;
  OverheadArgs oa;
  auto* bench_cmd = app.add_subcommand("bench", "measurements: overhead");
  bench_cmd->require_subcommand(1);
  auto* overhead_cmd = bench_cmd->add_subcommand(
      "overhead", "CPU time of a clamped-beam model against the bare linear ODE of its own beam");
  overhead_cmd->add_option("MODEL", oa.run.model, "model name")->required();
  overhead_cmd->add_option("--set", oa.run.sets, "parameter NAME=VALUE");
  overhead_cmd->add_option("--t-end", oa.run.t_end, "end time [s]");
  overhead_cmd->add_option("--dt-out", oa.run.dt_out, "output interval [s]");
  overhead_cmd->add_option("--rtol", oa.run.rtol, "relative tolerance");
  overhead_cmd->add_option("--atol", oa.run.atol, "absolute tolerance");
  overhead_cmd->add_option("--repeat", oa.repeat, "runs of each, for the median (3)");

  auto* reference_cmd = app.add_subcommand(
      "reference", "exact modal solution of a linear clamped-beam scene (steps, sine base motion)");
  reference_cmd->add_option("MODEL", rfa.model, "model name")->required();
  reference_cmd->add_option("--set", rfa.sets, "parameter NAME=VALUE");
  reference_cmd->add_option("--t-end", rfa.t_end, "end time [s]");
  reference_cmd->add_option("--dt-out", rfa.dt_out, "output interval [s]");
  reference_cmd->add_option("--out", rfa.out, "CSV file (default MODEL.reference.csv)");

  std::string thesis_out = "thesis-out";
  auto* thesis_cmd = app.add_subcommand(
      "thesis", "the main job: run the thesis's seven tests and print its tables 4-6 beside ours");
  thesis_cmd->add_option("--out", thesis_out, "folder for one CSV per model (default thesis-out)");

  // `flexframe Pendulum run`: say what is wrong instead of CLI11's "MODEL is required"
  if (argc > 1 && argv[1][0] != '-') {
    const std::string first = argv[1];
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == first;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      bool is_model = false;
      for (const ff::ModelSpec& m : ff::models()) is_model = is_model || m.name == first;
      std::cerr << "error: '" << first << "' is not a subcommand (" << names << ")"
                << (is_model ? "; to simulate the model: flexframe run " + first : "") << "\n";
      return kInputError;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kDone : kInputError;
  }
  try {
    if (app.got_subcommand("list")) return list_models();
    if (params->parsed()) return show_params(model);
    if (run_cmd->parsed()) return run(ra);
    if (structure_cmd->parsed()) return structure(model, sets);
    if (static_cmd->parsed()) return solve_static(sa);
    if (reference_cmd->parsed()) return reference(rfa);
    if (overhead_cmd->parsed()) return bench_overhead(oa);
    if (thesis_cmd->parsed()) {
      std::cout << ff::run_thesis(thesis_out).to_text();
      std::cout << "CSV files in " << thesis_out << "/\n";
      plot_thesis(thesis_out);
      return kDone;
    }
  } catch (const ff::Interrupted& e) {
    std::cerr << "stopped: " << e.what() << " by signal " << g_signal << "\n";
    return 128 + (g_signal ? g_signal : SIGINT);
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory while " << g_stage << "; the limits are " << memory_limits()
              << "; make the model smaller (e.g. fewer elements)\n";
    return kOutOfMemory;
  } catch (const std::exception& e) {
    const int code = exit_code(e);
    std::cerr << (code == kInternalError ? "internal error: " : "error: ") << e.what() << "\n";
    return code;
  }
  return kDone;
}
