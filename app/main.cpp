// app/main.cpp — the `flexframe` command line: list, params, run, structure, static.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "app/plot.hpp"
#include "core/assembler.hpp"
#include "core/csv_writer.hpp"
#include "core/errors.hpp"
#include "models/registry.hpp"
#include "models/thesis_report.hpp"
#include "solver/ida_solver.hpp"

namespace ff = flexframe;

namespace {

/// "NAME=VALUE" -> {NAME, VALUE}.
std::vector<std::pair<std::string, double>> parse_sets(const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ff::ParameterError("--set '" + s + "': expected NAME=VALUE");
    const std::string value = s.substr(eq + 1);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size())
      throw ff::ParameterError("--set '" + s + "': VALUE '" + value + "' is not a number");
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
  auto model = ff::build_model(spec, ff::resolve_params(spec, parse_sets(sets)));
  ff::Dae dae = ff::assemble(*model, spec.name);
  return {&spec, std::move(model), std::move(dae)};
}

int list_models() {
  for (const ff::ModelSpec& m : ff::models())
    std::cout << std::left << std::setw(20) << m.name << m.description << "\n";
  return 0;
}

int show_params(const std::string& name) {
  const ff::ModelSpec& spec = ff::find_model(name);
  std::cout << spec.name << ": " << spec.description << "\n";
  if (spec.params.empty()) std::cout << "  (no parameters)\n";
  for (const ff::ParamSpec& p : spec.params)
    std::cout << "  " << std::left << std::setw(10) << p.name << std::setw(12)
              << std::to_string(p.value).substr(0, 10) << std::setw(12) << p.unit << p.doc << "\n";
  std::cout << "defaults: --t-end " << spec.defaults.t_end << " --dt-out " << spec.defaults.dt_out
            << " --rtol " << spec.defaults.rtol << " --atol " << spec.defaults.atol << "\n";
  return 0;
}

struct RunArgs {
  std::string model, out;
  std::vector<std::string> sets, vars;
  double t_end = -1, dt_out = -1, rtol = -1, atol = -1, max_step = -1;
  long max_steps = -1;
};

/// Glob match with '*' (any run of characters) and '?' (one character).
bool glob(const char* p, const char* s) {
  if (*p == '\0') return *s == '\0';
  if (*p == '*') return glob(p + 1, s) || (*s && glob(p, s + 1));
  return *s && (*p == '?' || *p == *s) && glob(p + 1, s + 1);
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
      if (glob(patterns[p].c_str(), n.c_str())) keep = used[p] = true;
    if (!keep) continue;
    names.push_back(n);
    vars.push_back(dae.output_variables()[k]);
  }
  for (std::size_t p = 0; p < patterns.size(); ++p)
    if (!used[p])
      throw ff::ParameterError("--vars '" + patterns[p] +
                               "': matches no variable; names look like rev.phi, "
                               "body.frame_a.r_0[1] ('*' matches any run of characters)");
  return {names, vars};
}

int run(const RunArgs& a) {
  Built b = build(a.model, a.sets);
  ff::SolverOptions o = b.spec->defaults;
  if (a.t_end >= 0) o.t_end = a.t_end;
  if (a.dt_out >= 0) o.dt_out = a.dt_out;
  if (a.rtol >= 0) o.rtol = a.rtol;
  if (a.atol >= 0) o.atol = a.atol;
  if (a.max_step >= 0) o.max_step = a.max_step;
  if (a.max_steps > 0) o.max_steps = a.max_steps;
  const std::string path = a.out.empty() ? b.spec->name + ".csv" : a.out;
  auto [names, columns] = select_outputs(b.dae, a.vars);
  ff::CsvWriter csv(path, names, columns);
  std::cout << b.spec->name << ": " << b.dae.size() << " unknowns, "
            << b.dae.structure().states.size() << " states, t = " << o.t_start << " .. " << o.t_end
            << " s, rtol " << o.rtol << ", atol " << o.atol << std::endl;
  const auto start = std::chrono::steady_clock::now();
  ff::SolverStats stats;
  try {
    stats =
        ff::simulate(b.dae, o, [&](double t, const double* y, const double*) { csv.row(t, y); });
  } catch (const ff::SolverError&) {
    std::cerr << "kept " << csv.rows() << " rows up to the failure in " << path << "\n";
    throw;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << path << " (" << csv.rows() << " rows, " << names.size() + 1
            << " columns)\n";
  std::cout << stats.to_text() << "\n";
  std::cout << "wall time " << std::setprecision(4) << wall << " s (assembly excluded)\n";
  return 0;
}

int structure(const std::string& name, const std::vector<std::string>& sets) {
  Built b = build(name, sets);
  std::cout << b.dae.structure().to_text();
  return 0;
}

int solve_static(const std::string& name, const std::vector<std::string>& sets, double time) {
  Built b = build(name, sets);
  ff::StaticOptions so;
  so.time = time;
  const ff::StaticResult r = ff::solve_static(b.dae, so);
  std::cout << b.spec->name << ": static equilibrium at t = " << time << " s after "
            << r.pseudo_steps << " pseudo-time steps (" << r.newton_iterations
            << " Newton iterations), max residual " << r.residual_norm << "\n";
  for (int i = 0; i < b.dae.size(); ++i)
    if (b.dae.differential()[i])
      std::cout << "  " << b.dae.variable_names()[i] << " = " << std::setprecision(12) << r.y[i]
                << "\n";
  return 0;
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

  app.add_subcommand("list", "list the registered models");

  std::string model;
  auto* params = app.add_subcommand("params", "list a model's parameters with defaults and units");
  params->add_option("MODEL", model, "model name (see `flexframe list`)")->required();

  RunArgs ra;
  auto* run_cmd = app.add_subcommand("run", "simulate a model and write its trajectory as CSV");
  run_cmd->add_option("MODEL", ra.model, "model name")->required();
  run_cmd->add_option("--t-end", ra.t_end, "end time [s]")->check(CLI::PositiveNumber);
  run_cmd->add_option("--dt-out", ra.dt_out, "output interval [s]")->check(CLI::PositiveNumber);
  run_cmd->add_option("--rtol", ra.rtol, "relative tolerance")->check(CLI::PositiveNumber);
  run_cmd->add_option("--atol", ra.atol, "absolute tolerance")->check(CLI::PositiveNumber);
  run_cmd->add_option("--max-step", ra.max_step, "largest step [s]")->check(CLI::PositiveNumber);
  run_cmd->add_option("--set", ra.sets, "parameter NAME=VALUE (see `flexframe params MODEL`)");
  run_cmd->add_option("--max-steps", ra.max_steps, "steps allowed in the whole run")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--vars", ra.vars,
                      "record only variables matching these patterns ('*' wildcard), e.g. "
                      "'rev.*' 'body.frame_a.r_0[*]'");
  run_cmd->add_option("--out", ra.out, "CSV file (default MODEL.csv)");

  std::vector<std::string> sets;
  auto* structure_cmd =
      app.add_subcommand("structure", "unknowns, equations, states, roots, BLT blocks, index");
  structure_cmd->add_option("MODEL", model, "model name")->required();
  structure_cmd->add_option("--set", sets, "parameter NAME=VALUE");

  double time = 0.0;
  auto* static_cmd = app.add_subcommand("static", "static equilibrium: where does it settle");
  static_cmd->add_option("MODEL", model, "model name")->required();
  static_cmd->add_option("--set", sets, "parameter NAME=VALUE");
  static_cmd->add_option("--time", time, "time at which loads are evaluated [s]");

  std::string thesis_out = "thesis-out";
  auto* thesis_cmd = app.add_subcommand(
      "thesis", "the main job: run the thesis's seven tests and print its tables 4-6 beside ours");
  thesis_cmd->add_option("--out", thesis_out, "folder for one CSV per model (default thesis-out)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand("list")) return list_models();
    if (params->parsed()) return show_params(model);
    if (run_cmd->parsed()) return run(ra);
    if (structure_cmd->parsed()) return structure(model, sets);
    if (static_cmd->parsed()) return solve_static(model, sets, time);
    if (thesis_cmd->parsed()) {
      std::cout << ff::run_thesis(thesis_out).to_text();
      std::cout << "CSV files in " << thesis_out << "/\n";
      plot_thesis(thesis_out);
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
