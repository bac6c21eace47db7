#include "app/cli_common.hpp"

#include <cmath>

#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/text.hpp"
#include "models/scene.hpp"

namespace flexframe::cli {

std::string g_stage = "starting";

double number_option(const std::string& flag, const std::string& text, const std::string& rule,
                     bool (*ok)(double)) {
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why))
    throw ParameterError(flag + " must be " + rule + ", got '" + printable(text, 80) + "' (" + why +
                         ")");
  if (!ok(v)) throw ParameterError(flag + " must be " + rule + ", got " + printable(text, 80));
  return v;
}

void refuse_overwriting_input(const std::string& flag, const std::string& out,
                              const std::string& input) {
  if (same_file(out, input))
    throw ParameterError(flag + " " + printable(out) + " is the input " + printable(input) +
                         " itself; writing it would replace it: give another name");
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

std::vector<std::pair<std::string, double>> parse_sets(const ModelSpec& spec,
                                                       const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ParameterError("--set '" + s + "': expected NAME=VALUE");
    const std::string name = s.substr(0, eq), value = s.substr(eq + 1);
    // the parameter's words (modes=auto); an unknown name is left to resolve_params
    const ParamSpec* param = nullptr;
    for (const ParamSpec& p : spec.params)
      if (p.name == name) param = &p;
    ParamSpec plain(name, 0.0, "", "", ParamRange::between(0.0, 0.0));
    out.emplace_back(name, parse_param_value(param ? *param : plain, value));
  }
  return out;
}

Built build(const std::string& name, const std::vector<std::string>& sets, bool reduce) {
  const ModelSpec& spec = find_model_or_scene(name);
  std::string given;
  for (const std::string& s : sets) given += " " + s;
  const std::string what = spec.name + (given.empty() ? "" : " (" + given.substr(1) + ")");
  g_stage = "building " + what;
  auto model = build_model(spec, resolve_params(spec, parse_sets(spec, sets)));
  g_stage = "assembling " + what;
  AssembleOptions options;
  options.reduce = reduce;
  Dae dae = assemble(*model, spec.name, options);
  g_stage = "solving " + what + ", " + std::to_string(dae.size()) + " unknowns";
  return {&spec, std::move(model), std::move(dae)};
}

SolverOptions solver_options(const ModelSpec& spec, const RunArgs& a) {
  SolverOptions o = spec.defaults;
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
      o.method = Method::ida;
    } else if (a.method == "genalpha") {
      o.method = Method::genalpha;
    } else if (a.method == "rk4") {
      o.method = Method::rk4;
    } else {
      throw ParameterError("--method must be ida, genalpha or rk4, got '" +
                           printable(a.method, 40) + "'");
    }
  }
  // an option the chosen method does not use is a mistake to point out, not to ignore
  if (!a.dt.empty() && o.method == Method::ida)
    throw ParameterError("--dt " + printable(a.dt, 40) +
                         ": ida chooses its own steps; --dt is the step of --method genalpha or "
                         "rk4 (--max-step bounds ida's steps)");
  if (!a.rho_inf.empty() && o.method != Method::genalpha)
    throw ParameterError("--rho-inf " + printable(a.rho_inf, 40) +
                         ": only --method genalpha has a high-frequency damping rho_inf");
  if (!a.dt.empty()) o.dt = number_option("--dt", a.dt, seconds, positive_finite);
  if (!a.rho_inf.empty())
    o.rho_inf = number_option("--rho-inf", a.rho_inf, "a number from 0 to 1", finite);
  // the ranges (rtol in [1e-14, 0.1]) and the rules that join options (the output rows)
  check_solver_options(o);
  return o;
}

}  // namespace flexframe::cli
