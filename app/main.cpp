// app/main.cpp — the `flexframe` command line: list, params, run, structure, static, reference,
// bench (app/bench.hpp), sweep (app/sweep.hpp), plot, view (app/view.hpp), thesis.
//
// Exit codes (docs/errors.md): 0 done; 1 an internal error; 2 bad input (options, parameters,
// model); 3 the solver failed; 4 a result could not be written; 5 out of memory; 128 + signal
// when interrupted (130 for SIGINT, 143 for SIGTERM).
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <new>
#include <optional>
#include <set>

#include "app/bench.hpp"
#include "app/cli_common.hpp"
#include "app/fe_cli.hpp"
#include "app/plot.hpp"
#include "app/progress.hpp"
#include "app/sweep.hpp"
#include "app/view.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "flexframe/solver/linear_modes.hpp"
#include "flexframe/version.hpp"
#include "models/modal_reference.hpp"
#include "models/registry.hpp"
#include "models/scene.hpp"
#include "models/thesis_reference.hpp"
#include "models/thesis_report.hpp"

namespace ff = flexframe;
using namespace flexframe::cli;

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

int list_models() {
  std::size_t width = 0;
  for (const ff::ModelSpec& m : ff::models()) width = std::max(width, m.name.size());
  for (const ff::ModelSpec& m : ff::models())
    std::cout << std::left << std::setw(static_cast<int>(width + 2)) << m.name << m.description
              << "\n";
  return kDone;
}

int show_params(const std::string& name) {
  const ff::ModelSpec& spec = ff::find_model_or_scene(name);
  // a scene's text is escaped when it is read; printable() again, so no listing depends on it
  std::cout << ff::printable(spec.name) << ": " << ff::printable(spec.description) << "\n";
  if (spec.params.empty()) std::cout << "  (no parameters)\n";
  std::size_t w_name = 4, w_value = 7, w_unit = 4, w_range = 5;
  for (const ff::ParamSpec& p : spec.params) {
    w_name = std::max(w_name, p.name.size());
    w_value = std::max(w_value, ff::exact_text(p.value).size());
    w_unit = std::max(w_unit, p.unit.size());
    w_range = std::max(w_range, p.range_text().size());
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
    line(p.name, ff::exact_text(p.value), p.unit, p.range_text(), p.doc);
  const ff::SolverOptions& d = spec.defaults;
  std::cout << "defaults: --t-end " << ff::exact_text(d.t_end) << " --dt-out "
            << ff::exact_text(d.dt_out) << " --rtol " << ff::exact_text(d.rtol) << " --atol "
            << ff::exact_text(d.atol) << "\n";
  return kDone;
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
      if (warned_.insert(component).second) {
        if (before_print) before_print();  // e.g. clear a progress line
        std::cerr << "warning: " << text
                  << (t ? " (first at t = " + ff::exact_text(*t) + " s)" : std::string()) << "\n";
      }
  }
  std::function<void()> before_print;

 private:
  const ff::Dae& dae_;
  ff::Dae::Workspace ws_;
  std::vector<std::pair<const ff::Component*, std::string>> found_;
  std::set<const ff::Component*> warned_;
};

int run(const RunArgs& a) {
  Built b = build(a.model, a.sets, !a.no_reduce);
  const ff::SolverOptions defaults = solver_options(*b.spec, a);
  const std::string path = a.out.empty() ? b.spec->name + ".csv" : a.out;
  ff::cli::refuse_overwriting_input("--out", path, a.model);  // a scene file
  // a scene's "outputs" unless --vars chooses
  ff::OutputSelection sel =
      a.vars.empty() && !b.spec->outputs.empty()
          ? ff::select_outputs(b.dae, b.spec->outputs, b.spec->name + "'s outputs pattern")
          : ff::select_outputs(b.dae, a.vars, "--vars");
  const std::size_t n_columns = sel.names.size() + 1;
  ff::SolverOptions o = defaults;
  o.stop_request = &g_signal;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);  // the terminal closed: stop as for SIGTERM, rows kept
  const auto out = ff::open_results(b.dae, path, std::move(sel));
  ff::ResultWriter& csv = *out;
  ValidityWarnings warnings(b.dae);
  ProgressLine progress(o.t_start, o.t_end, !a.quiet);
  warnings.before_print = [&progress] { progress.finish(); };  // the next update redraws it
  std::cout << b.spec->name << ": " << b.dae.full_size() << " unknowns (" << b.dae.size()
            << " for the solver), " << b.dae.structure().states.size()
            << " states, t = " << o.t_start << " .. " << o.t_end << " s, ";
  if (o.method == ff::Method::ida) {
    std::cout << "rtol " << o.rtol << ", atol " << o.atol << std::endl;
  } else {
    std::cout << ff::method_name(o.method) << ", dt " << o.dt << " s";
    if (o.method == ff::Method::genalpha) std::cout << ", rho_inf " << o.rho_inf;
    std::cout << std::endl;
  }
  // what the components chose for the user (a modal beam's modes), as `structure` shows it
  for (const std::string& note : b.dae.structure().notes) std::cout << "  " << note << "\n";
  const std::string undamped = undamped_warning(*b.model, *b.spec, o.method);
  if (!undamped.empty()) std::cerr << "warning: " << undamped << std::endl;
  o.progress = [&progress](double t, long steps) { progress.update(t, steps); };
  const auto start = std::chrono::steady_clock::now();
  ff::SolverStats stats;
  try {
    stats = ff::simulate(b.dae, o, [&](double t, const double* y, const double*) {
      csv.row(t, y);
      warnings.check(y, t);
    });
  } catch (const ff::SolverError&) {
    progress.finish();
    // the writer's destructor closes the file: it keeps every row, under a name that says so
    if (csv.rows() > 0)
      std::cerr << "kept " << csv.rows() << (csv.rows() == 1 ? " row" : " rows")
                << " up to the failure in " << csv.writing_path()
                << (csv.writing_path() != path ? " (" + path + " is left as it was)" : "") << "\n";
    throw;
  }
  progress.finish();
  csv.commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << path << " (" << csv.rows() << " rows, " << n_columns << " columns)\n";
  std::cout << stats.to_text() << "\n";
  std::cout << "wall time " << std::setprecision(4) << wall << " s (assembly excluded)\n";
  return kDone;
}

int structure(const std::string& name, const std::vector<std::string>& sets, bool reduce) {
  Built b = build(name, sets, reduce);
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
  std::unique_ptr<ff::ResultWriter> csv;
  if (!a.out.empty()) {
    ff::OutputSelection sel = ff::select_outputs(b.dae, a.vars, "--vars");
    ff::cli::refuse_overwriting_input("--out", a.out, a.model);
    csv = ff::open_results(b.dae, a.out, std::move(sel));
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
  bool any_state = false;
  for (int i = 0; i < b.dae.size(); ++i)
    if (b.dae.differential()[i]) {
      any_state = true;
      std::cout << "  " << b.dae.variable_names()[i] << " = " << std::setprecision(12)
                << r.y[b.dae.full_index(i)] << "\n";
    }
  if (!any_state && !csv)
    std::cout << "  (no states to show: --out FILE.csv [--vars ...] writes the unknowns)\n";
  if (csv) {
    csv->row(time, r.y.data());
    csv->commit();
    std::cout << "wrote " << a.out << "\n";
  }
  return kDone;
}

/// The options of `modes`, as given.
struct ModesArgs {
  std::string model, count;
  std::vector<std::string> sets;
};

/// The lowest eigenvalues of the model linearised about its static equilibrium at t = 0.
int linear_modes(const ModesArgs& a) {
  const double count =
      a.count.empty()
          ? 10.0
          : number_option("--count", a.count, "a whole number from 1 to 100000",
                          [](double v) { return v >= 1.0 && v <= 1e5 && v == std::floor(v); });
  Built b = build(a.model, a.sets);
  constexpr int kMaxDense = 4000;  // dense eigensolver: 8·n² bytes thrice and O(n³) time
  if (b.dae.size() > kMaxDense)
    throw ff::ParameterError(b.spec->name + ": " + std::to_string(b.dae.size()) +
                             " unknowns for the solver; `modes` solves a dense eigenproblem and "
                             "takes at most " +
                             std::to_string(kMaxDense) + " (fewer elements, or a modal beam)");
  const ff::StaticResult r = ff::solve_static(b.dae);
  std::vector<double> y(b.dae.size());
  b.dae.restrict(r.y.data(), y.data());
  const std::vector<ff::LinearMode> modes = ff::linear_modes(b.dae, 0.0, y);
  std::cout << b.spec->name << ": " << modes.size()
            << " finite eigenvalues of the DAE linearised about its static equilibrium (t = 0), "
            << b.dae.size() << " unknowns\n";
  if (modes.empty()) {
    std::cout << "  (none: the model has no states, nothing in it can oscillate)\n";
    return kDone;
  }
  std::cout << "  mode  frequency [Hz]  damping ratio  eigenvalue [1/s]\n";
  for (std::size_t k = 0; k < modes.size() && k < static_cast<std::size_t>(count); ++k)
    std::cout << "  " << std::setw(4) << k + 1 << "  " << std::setw(14) << std::setprecision(8)
              << modes[k].frequency << "  " << std::setw(13) << std::setprecision(4)
              << modes[k].damping << "  " << std::setprecision(8) << modes[k].lambda.real()
              << (modes[k].lambda.imag() >= 0 ? " + " : " - ") << std::abs(modes[k].lambda.imag())
              << "i\n";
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
  ff::cli::refuse_overwriting_input("--out", path, a.model);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double> times = ff::output_times(o.t_start, o.t_end, o.dt_out);
  const ff::ModalReference ref(*b.model, b.dae, o.t_start);
  ref.check_inputs(times);
  std::cout << ref.describe() << std::endl;
  std::vector<int> columns(ref.names().size());
  for (std::size_t k = 0; k < columns.size(); ++k) columns[k] = static_cast<int>(k);
  const auto out = ff::open_results(path, ref.names(), columns);
  ff::ResultWriter& csv = *out;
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

/// The time column of a result file, or empty when it cannot be read (plot() then says why).
std::vector<double> times_of(const std::string& csv) {
  try {
    return ff::read_results(csv).columns[0];
  } catch (const ff::ParameterError&) {
    return {};
  }
}

/// The times of the last `count` local maxima of column `name` of `csv` (empty if fewer).
std::vector<double> last_maxima_times(const std::string& csv, const std::string& name, int count) {
  try {
    const ff::ResultTable t = ff::read_results(csv);
    const int k = t.find(name);
    if (k < 0) return {};
    const std::vector<double>&x = t.columns[k], &time = t.columns[0];
    std::vector<double> at;
    for (std::size_t i = 1; i + 1 < x.size(); ++i)
      if (x[i] > x[i - 1] && x[i] >= x[i + 1]) at.push_back(time[i]);
    if (static_cast<int>(at.size()) < count) return {};
    return {at.end() - count, at.end()};
  } catch (const ff::ParameterError&) {
    return {};
  }
}

/// Dymola's and Abaqus's values of a table as reference points: each component i (those with
/// `use[i]`) at time `first` (the first amplitude) and at the run's last time (the steady state).
std::vector<ff::PlotMarks> table_marks(const std::string& table, const ff::thesis::Pair& first,
                                       const ff::thesis::Pair& steady, std::array<bool, 3> use,
                                       double t_end) {
  std::vector<ff::PlotMarks> marks{{"Dymola, table " + table, {}, {}, 6},
                                   {"Abaqus, table " + table, {}, {}, 8}};
  for (int i = 0; i < 3; ++i) {
    if (!use[i]) continue;
    for (int s = 0; s < 2; ++s) {
      const ff::thesis::Row& a = s == 0 ? first.dymola : first.abaqus;
      const ff::thesis::Row& b = s == 0 ? steady.dymola : steady.abaqus;
      marks[s].x.insert(marks[s].x.end(), {ff::thesis::kFirstAmplitudeTime, t_end});
      marks[s].y.insert(marks[s].y.end(), {a[i], b[i]});
    }
  }
  return marks;
}

/// Figures like the thesis's 10–19, from the CSV files of `flexframe thesis`, with the Dymola
/// and Abaqus values of its tables 4–6 as reference points.
void plot_thesis(const std::string& dir) {
  namespace th = ff::thesis;
  const std::vector<ff::PlotSeries> u = {
      {"beam.u_b[1]", "u_x"}, {"beam.u_b[2]", "u_y"}, {"beam.u_b[3]", "u_z"}};
  const std::vector<ff::PlotSeries> rot = {
      {"beam.theta_b[1]", "rot_x"}, {"beam.theta_b[2]", "rot_y"}, {"beam.theta_b[3]", "rot_z"}};
  auto one = [](const std::string& c, const std::string& t) {
    return std::vector<ff::PlotSeries>{{c, t}};
  };
  std::vector<ff::Figure> figs;
  auto add = [&](const std::string& model, const std::string& fig, const std::string& title,
                 const std::string& ylabel, const std::vector<ff::PlotSeries>& s,
                 std::vector<ff::PlotMarks> marks = {}) {
    figs.push_back({dir + "/" + model + ".csv", dir + "/" + fig + ".svg", title, ylabel, s, marks});
  };
  auto end_of = [&](const std::string& model) {
    const std::vector<double> t = times_of(dir + "/" + model + ".csv");
    return t.empty() ? 0.0 : t.back();
  };
  const double t1 = end_of("ForceXZTorqueXZ"), t2 = end_of("ForceYGTorqueY");
  add("ForceXZTorqueXZ", "fig10_ForceXZTorqueXZ_translation",
      "ForceXZTorqueXZ: frame_b relative to frame_a", "displacement [m]", u,
      table_marks("4", th::kTable4FirstTranslation, th::kTable4SteadyTranslation,
                  {true, true, true}, t1));
  add("ForceXZTorqueXZ", "fig10_ForceXZTorqueXZ_rotation", "ForceXZTorqueXZ: frame_b rotation",
      "rotation [rad]", rot,
      table_marks("4", th::kTable4FirstRotation, th::kTable4SteadyRotation, {true, true, true},
                  t1));
  // table 5 gives y and z only
  add("ForceYGTorqueY", "fig11_ForceYGTorqueY_translation",
      "ForceYGTorqueY: frame_b relative to frame_a", "displacement [m]", u,
      table_marks("5", th::kTable5FirstTranslation, th::kTable5SteadyTranslation,
                  {false, true, true}, t2));
  add("ForceYGTorqueY", "fig11_ForceYGTorqueY_rotation", "ForceYGTorqueY: frame_b rotation",
      "rotation [rad]", rot,
      table_marks("5", th::kTable5FirstRotation, th::kTable5SteadyRotation, {false, true, true},
                  t2));
  const char* dirs[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    const std::string m = std::string("Translation") + dirs[i];
    const std::string k = std::to_string(i + 1);
    // table 6: the mean of the eight last maxima, drawn at the times of this run's last eight
    std::vector<ff::PlotMarks> marks;
    const std::vector<double> at =
        last_maxima_times(dir + "/" + m + ".csv", "beam.u_b[" + k + "]", 8);
    if (!at.empty())
      marks = {{"Dymola, table 6 (mean of the last 8 maxima)", at,
                std::vector<double>(at.size(), th::kTable6.dymola[i]), 6},
               {"Abaqus, table 6 (mean of the last 8 maxima)", at,
                std::vector<double>(at.size(), th::kTable6.abaqus[i]), 8}};
    add(m, "fig" + std::to_string(12 + 2 * i) + "_" + m + "_local",
        m + ": local displacement of frame_b", "displacement [m]", u, marks);
    add(m, "fig" + std::to_string(13 + 2 * i) + "_" + m + "_global",
        m + ": world motion of frame_b", "position [m]",
        one("beam.frame_b.r_0[" + k + "]", "r_0[" + k + "]"));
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

/// The options of `plot`, as given.
struct PlotArgs {
  std::string results, out, title, ylabel;
  std::vector<std::string> vars, vs;
};

/// `flexframe plot RESULTS VAR... [--vs OTHER]...`: the variables against time, every result
/// file's over the first's.
int plot_results(const PlotArgs& a) {
  std::vector<ff::ResultTable> tables{ff::read_results(a.results)};
  for (const std::string& other : a.vs) tables.push_back(ff::read_results(other));
  ff::LinePlot p;
  p.out =
      a.out.empty() ? std::filesystem::path(a.results).replace_extension(".svg").string() : a.out;
  for (const ff::ResultTable& t : tables) {
    ff::cli::refuse_overwriting_input("--out", p.out, t.path);
    for (const std::string& w : t.warnings) std::cerr << "warning: " << w << "\n";
  }
  const std::vector<int> chosen = tables[0].select(a.vars);
  // beyond this, the legend fills the figure and gnuplot takes minutes; nobody reads such a plot
  constexpr std::size_t kMaxCurves = 100;
  if (chosen.size() * tables.size() > kMaxCurves)
    throw ff::ParameterError(std::to_string(chosen.size() * tables.size()) +
                             " curves: a plot shows at most " + std::to_string(kMaxCurves) +
                             "; choose fewer variables or files");
  std::string names;
  for (int k : chosen)
    names += (names.empty() ? "" : ", ") + ff::printable(tables[0].names[k], 200);
  p.title = a.title.empty() ? std::filesystem::path(a.results).filename().string() : a.title;
  p.ylabel = a.ylabel.empty() ? (chosen.size() == 1 ? names : std::string("value")) : a.ylabel;
  const bool several = tables.size() > 1;
  for (std::size_t f = 0; f < tables.size(); ++f) {
    const ff::ResultTable& t = tables[f];
    const std::string file = std::filesystem::path(t.path).filename().string();
    for (int k0 : chosen) {
      const std::string& name = tables[0].names[k0];
      const int k = t.find(name);
      if (k < 0)
        throw ff::ParameterError(ff::printable(t.path) + ": has no variable " +
                                 ff::printable(name) + " (which " + ff::printable(a.results) +
                                 " has); --vs compares the same variables");
      p.curves.push_back(
          {several ? name + " (" + file + ")" : name, t.columns[0], t.columns[k], f > 0});
    }
  }
  // a curve without a finite value has nothing to draw; a plot of such curves alone is bad input
  std::vector<ff::PlotCurve> drawable;
  for (ff::PlotCurve& c : p.curves) {
    const bool any = std::any_of(c.y.begin(), c.y.end(), [](double v) { return std::isfinite(v); });
    if (any)
      drawable.push_back(std::move(c));
    else
      std::cerr << "warning: " << ff::printable(c.title) << " has no finite value (its "
                << c.y.size() << " values are nan or inf); it is not drawn\n";
  }
  if (drawable.empty())
    throw ff::ParameterError(ff::printable(a.results) + ": " + names.substr(0, 200) +
                             ": no finite value to plot");
  p.curves = std::move(drawable);
  const std::string err = ff::plot_lines(p);
  if (!err.empty()) throw ff::WriteError(err);
  std::cout << "wrote " << p.out << " (" << p.curves.size()
            << (p.curves.size() == 1 ? " curve" : " curves") << " from " << tables.size()
            << (tables.size() == 1 ? " file" : " files") << ": " << names << ")\n";
  return kDone;
}

}  // namespace

int main(int argc, char** argv) {
  // beyond the file size limit (ulimit -f) a write fails with EFBIG and the run says so (exit
  // 4), instead of SIGXFSZ ending the process without a word
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"flexframe: equation-based multibody models with flexible beams"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "flexframe " FLEXFRAME_VERSION_STRING);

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
  run_cmd->add_flag("--quiet", ra.quiet,
                    "no progress line (shown on a terminal for runs longer than a second)");
  run_cmd->add_option("--max-rows", ra.max_rows, "output rows allowed (10000000)");
  run_cmd->add_flag(
      "--no-reduce", ra.no_reduce,
      "integrate every unknown: no removal of constants, aliases and assignments (for "
      "comparing)");
  run_cmd->add_option("--vars", ra.vars,
                      "record only variables matching these patterns ('*' wildcard), e.g. "
                      "'rev.*' 'body.frame_a.r_0[*]'");
  run_cmd->add_option("--out", ra.out,
                      "result file (default MODEL.csv): .mat writes MAT v4 as Dymola and "
                      "OpenModelica do, any other name CSV; written as FILE.incomplete.csv "
                      "(.mat) until the run ends");

  std::vector<std::string> sets;
  auto* structure_cmd =
      app.add_subcommand("structure", "unknowns, equations, states, roots, BLT blocks, index");
  structure_cmd->add_option("MODEL", model, "model name")->required();
  structure_cmd->add_option("--set", sets, "parameter NAME=VALUE");
  bool no_reduce = false;
  structure_cmd->add_flag(
      "--no-reduce", no_reduce,
      "show the system without the reduction (constants, aliases, assignments)");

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
  StudyArgs wpa, sca;
  ModesArgs ma;
  auto* modes_cmd = app.add_subcommand(
      "modes", "frequencies and damping of the model linearised about its static equilibrium");
  modes_cmd->add_option("MODEL", ma.model, "model name")->required();
  modes_cmd->add_option("--set", ma.sets, "parameter NAME=VALUE");
  modes_cmd->add_option("--count", ma.count, "how many of the lowest to print (10)");

  auto* bench_cmd = app.add_subcommand("bench", "measurements: overhead, wp, scaling");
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
  overhead_cmd->add_flag("--no-reduce", oa.run.no_reduce, "the model without the reduction");
  auto* wp_cmd = bench_cmd->add_subcommand(
      "wp",
      "work-precision: IDA over rtol, genalpha and rk4 over dt against the exact modal "
      "reference; DIR/wp.csv and DIR/wp.svg");
  wp_cmd->add_option("MODEL", wpa.run.model, "a clamped-beam scene (see `flexframe reference`)")
      ->required();
  wp_cmd->add_option("--out", wpa.out_dir, "folder for wp.csv and wp.svg")->required();
  wp_cmd->add_option("--set", wpa.run.sets, "parameter NAME=VALUE");
  wp_cmd->add_option("--t-end", wpa.run.t_end, "end time [s] (the model's; --quick: 0.02)");
  wp_cmd->add_option("--dt-out", wpa.run.dt_out, "output interval [s] (the model's)");
  wp_cmd->add_option("--repeat", wpa.repeat,
                     "runs of each, for the median wall time (3; 1 when a run takes over 5 s)");
  wp_cmd->add_option("--budget", wpa.budget, "wall seconds allowed per run (60)");
  wp_cmd->add_flag("--quick", wpa.quick, "a short run and few points (for tests)");
  wp_cmd->add_option("--modes", wpa.modes,
                     "comma-separated modal choices to compare, each against the full beam: 0 "
                     "(full), n normal modes, auto or auto:TOL, qs (quasi-static axial and "
                     "torsion); e.g. 0,6,12,auto:1e-3,qs");
  auto* scaling_cmd = bench_cmd->add_subcommand(
      "scaling",
      "CPU time per simulated second against nelm (ForceXZTorqueXZ) and the number of beams "
      "(BeamChain); DIR/scaling.csv and DIR/scaling.svg, fitted log-log slopes");
  scaling_cmd->add_option("--out", sca.out_dir, "folder for scaling.csv and scaling.svg")
      ->required();
  scaling_cmd->add_option("--t-end", sca.run.t_end,
                          "simulated span of every run [s] (0.1; --quick: 0.005)");
  scaling_cmd->add_option("--repeat", sca.repeat, "runs of each, for the median (3)");
  scaling_cmd->add_option("--budget", sca.budget, "wall seconds allowed per run (60)");
  scaling_cmd->add_flag("--quick", sca.quick, "two small sizes per family (for tests)");

  auto* reference_cmd = app.add_subcommand(
      "reference", "exact modal solution of a linear clamped-beam scene (steps, sine base motion)");
  reference_cmd->add_option("MODEL", rfa.model, "model name")->required();
  reference_cmd->add_option("--set", rfa.sets, "parameter NAME=VALUE");
  reference_cmd->add_option("--t-end", rfa.t_end, "end time [s]");
  reference_cmd->add_option("--dt-out", rfa.dt_out, "output interval [s]");
  reference_cmd->add_option("--out", rfa.out,
                            "result file, CSV or .mat (default MODEL.reference.csv)");

  FeArgs fea;
  auto* fe_cmd = app.add_subcommand(
      "fe", "an FE body from files (docs/fe-import.md): its data, frequencies, static deflection");
  fe_cmd->add_option("FOLDER", fea.folder,
                     "mass.mtx, stiffness.mtx, dofs.txt, nodes.txt, "
                     "frame_a.txt, frame_b.txt");
  fe_cmd->add_option("--modes", fea.modes, "n normal modes, or auto (with --mode-tol)");
  fe_cmd->add_option("--f-max", fea.f_max, "keep every normal mode up to F [Hz]");
  fe_cmd->add_option("--mode-tol", fea.mode_tol, "target of modes = auto (1e-3)");
  fe_cmd->add_option("--frequencies", fea.frequencies, "how many frequencies to print (6)");
  fe_cmd->add_option("--load", fea.load,
                     "fx,fy,fz,tx,ty,tz at frame_b: print its static deflection");
  fe_cmd->add_option("--export-beam", fea.export_folder,
                     "write the thesis beam's FE files to DIR instead (a worked example)");
  fe_cmd->add_option("--nelm", fea.beam_nelm, "elements of the exported beam (5)");

  ff::cli::SweepArgs swa;
  auto* sweep_cmd = app.add_subcommand(
      "sweep",
      "run a model over a grid of parameter values in parallel threads (and under mpirun -n N "
      "across processes): one result per run and DIR/summary.csv");
  sweep_cmd->add_option("MODEL", swa.run.model, "model name or scene.json")->required();
  sweep_cmd
      ->add_option("--set", swa.run.sets,
                   "NAME=VALUE, NAME=A:B:N (N values from A to B) or NAME=V1,V2,...; every "
                   "combination runs")
      ->required();
  sweep_cmd->add_option("--out", swa.out_dir, "folder for run_NNN.csv and summary.csv")->required();
  sweep_cmd->add_option("--jobs", swa.jobs,
                        "threads per process (default: the cores; 1 under mpirun)");
  sweep_cmd->add_option("--format", swa.format, "csv (default) or mat");
  sweep_cmd->add_option("--summary", swa.summary,
                        "variables whose final value and largest |value| the summary gives");
  sweep_cmd->add_option("--vars", swa.run.vars, "record only variables matching these patterns");
  sweep_cmd->add_option("--t-end", swa.run.t_end, "end time [s]");
  sweep_cmd->add_option("--dt-out", swa.run.dt_out, "output interval [s]");
  sweep_cmd->add_option("--rtol", swa.run.rtol, "relative tolerance");
  sweep_cmd->add_option("--atol", swa.run.atol, "absolute tolerance");
  sweep_cmd->add_option("--method", swa.run.method, "ida, genalpha or rk4");
  sweep_cmd->add_option("--dt", swa.run.dt, "step of genalpha and rk4 [s]");
  sweep_cmd->add_option("--max-steps", swa.run.max_steps, "steps allowed per run");

  ff::cli::ViewArgs va;
  auto* view_cmd = app.add_subcommand(
      "view",
      "a result file as a 3-D animation: one HTML page that opens offline (beams from their "
      "node outputs, bodies, frames; time slider, play/pause), and a VTK series for ParaView");
  view_cmd->add_option("RESULTS", va.results, "result file of `run` (CSV or .mat)")->required();
  view_cmd->add_option("--out", va.out, "page.html (default RESULTS with .html)");
  view_cmd->add_option("--scale", va.scale,
                       "magnification of the beams' deformation (1: true scale), e.g. 50");
  view_cmd->add_option("--vtk", va.vtk,
                       "also write DIR/RESULTS.pvd and one .vtp per frame (only these when "
                       "--out is not given)");
  view_cmd->add_option("--max-frames", va.max_frames,
                       "rows shown at most, evenly spaced with the first and the last (600)");

  PlotArgs pa;
  auto* plot_cmd = app.add_subcommand(
      "plot", "plot variables of a result file (CSV or .mat) against time, as SVG or PNG");
  plot_cmd->add_option("RESULTS", pa.results, "result file of `run` (CSV or .mat)")->required();
  plot_cmd->add_option("VAR", pa.vars, "variables, or patterns with '*', e.g. 'beam.u_b[*]'")
      ->required();
  plot_cmd->add_option("--vs", pa.vs,
                       "another result file with the same variables, drawn dashed over the "
                       "first (repeatable)");
  plot_cmd->add_option("--out", pa.out, "FILE.svg or FILE.png (default RESULTS with .svg)");
  plot_cmd->add_option("--title", pa.title, "title (default the file's name)");
  plot_cmd->add_option("--ylabel", pa.ylabel, "label of the value axis, with its unit");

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
  // no option takes an empty value: `--t-end ''` or `--out ''` is a slip, not the default
  std::vector<CLI::App*> commands{&app};
  for (std::size_t k = 0; k < commands.size(); ++k)  // every level: bench wp's options too
    for (CLI::App* sub : commands[k]->get_subcommands({})) commands.push_back(sub);
  for (CLI::App* command : commands)
    for (CLI::Option* opt : command->get_options())
      if (opt->get_items_expected_max() > 0)
        opt->check(CLI::Validator(
            [](std::string& v) {
              return v.empty() ? std::string("an empty value; give one, or leave the option out")
                               : std::string();
            },
            "", "nonempty"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kDone : kInputError;
  }
  try {
    if (app.got_subcommand("list")) return list_models();
    if (params->parsed()) return show_params(model);
    if (run_cmd->parsed()) return run(ra);
    if (structure_cmd->parsed()) return structure(model, sets, !no_reduce);
    if (static_cmd->parsed()) return solve_static(sa);
    if (modes_cmd->parsed()) return linear_modes(ma);
    if (reference_cmd->parsed()) return reference(rfa);
    if (overhead_cmd->parsed()) return bench_overhead(oa);
    if (wp_cmd->parsed()) return bench_wp(wpa);
    if (scaling_cmd->parsed()) return bench_scaling(sca);
    if (fe_cmd->parsed()) {
      if (fea.folder.empty() && fea.export_folder.empty())
        throw ff::ParameterError("fe: give FOLDER, or --export-beam DIR");
      return fe_info(fea);
    }
    if (plot_cmd->parsed()) return plot_results(pa);
    if (view_cmd->parsed()) return ff::cli::view(va);
    if (sweep_cmd->parsed()) {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      std::signal(SIGHUP, on_signal);
      const int code = ff::cli::sweep(swa, &g_signal);
      return code == 130 ? 128 + (g_signal ? g_signal : SIGINT) : code;
    }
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
    // a message may quote input files (names, headers, paths): nothing raw reaches the terminal
    std::cerr << (code == kInternalError ? "internal error: " : "error: ")
              << ff::printable(e.what(), 4000) << "\n";
    return code;
  }
  return kDone;
}
