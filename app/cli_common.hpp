// app/cli_common.hpp — what the subcommands of `flexframe` share: number options checked in one
// line, a model built from `--set NAME=VALUE`, and solver options from the flags of `run`.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexframe/core/dae.hpp"
#include "flexframe/core/model.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "models/registry.hpp"

namespace flexframe::cli {

/// What the program is doing, for the out-of-memory message.
extern std::string g_stage;

/// A number option given on the command line, checked against its rule in one line:
/// "--t-end must be a positive finite number of seconds, got nan".
/// @throws ParameterError.
double number_option(const std::string& flag, const std::string& text, const std::string& rule,
                     bool (*ok)(double));
bool positive_finite(double v);

/// @throws ParameterError when `out` names the same existing file as `input` (links followed:
/// `./r.csv`, a link to it and `r.csv` are one file), which writing would replace; a model's
/// name, which names no file, is never refused.
void refuse_overwriting_input(const std::string& flag, const std::string& out,
                              const std::string& input);
bool finite(double v);
bool whole_count(double v);

/// "NAME=VALUE" -> {NAME, VALUE}; VALUE a number or one of the parameter's words in `spec`
/// (modes=auto). @throws ParameterError.
std::vector<std::pair<std::string, double>> parse_sets(const ModelSpec& spec,
                                                       const std::vector<std::string>& sets);

/// A registered model, built with its parameters and assembled.
struct Built {
  const ModelSpec* spec;
  std::unique_ptr<Model> model;
  Dae dae;
};

/// With reduce false, the solvers get the full system (`--no-reduce`: AssembleOptions::reduce).
/// @throws ParameterError or ModelError naming the model and what is wrong.
Built build(const std::string& name, const std::vector<std::string>& sets, bool reduce = true);

/// The options of `run`, as given (empty when not given): checked once, in solver_options().
struct RunArgs {
  std::string model, out;
  std::vector<std::string> sets, vars;
  std::string t_end, dt_out, rtol, atol, max_step, max_steps, max_rows;
  std::string method, dt, rho_inf;
  bool no_reduce = false;  ///< `--no-reduce`: integrate every unknown (for comparisons)
  bool quiet = false;      ///< `--quiet`: no progress line
};

/// The defaults of `spec` with the options given on the command line.
/// @throws ParameterError naming the option, the rule and the value.
SolverOptions solver_options(const ModelSpec& spec, const RunArgs& a);

}  // namespace flexframe::cli
