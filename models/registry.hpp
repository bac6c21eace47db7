// models/registry.hpp — named scene builders with documented parameters.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/model.hpp"
#include "solver/ida_solver.hpp"

namespace flexframe {

struct ParamSpec {
  std::string name;
  double value;  ///< default
  std::string unit;
  std::string doc;  ///< one line of meaning
};

/// Parameter values of one build, by name.
class ParamValues {
 public:
  explicit ParamValues(std::map<std::string, double> v) : v_(std::move(v)) {}
  /// @throws ParameterError for a name the model does not declare (a bug in the builder).
  double operator()(const std::string& name) const;

 private:
  std::map<std::string, double> v_;
};

struct ModelSpec {
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  SolverOptions defaults;  ///< suggested t_end, dt_out, tolerances
  std::function<void(Model&, const ParamValues&)> build;
};

/// Every registered model, in the order `flexframe list` shows them.
const std::vector<ModelSpec>& models();
/// @throws ModelError naming the registered models if `name` is not one of them.
const ModelSpec& find_model(const std::string& name);
/// Defaults overridden by `sets` ({name, value} pairs).
/// @throws ParameterError for unknown names, listing the valid ones.
ParamValues resolve_params(const ModelSpec& spec,
                           const std::vector<std::pair<std::string, double>>& sets);
/// Builds the model with the given parameters.
std::unique_ptr<Model> build_model(const ModelSpec& spec, const ParamValues& values);

// One function per model file.
ModelSpec pendulum_spec();
ModelSpec reversed_pendulum_spec();
ModelSpec free_fall_spec();
ModelSpec sliding_mass_spec();
ModelSpec pendulum_chain_spec();
/// The thesis models, their Reversed and Flipped variants, FreeBeam and the chains.
std::vector<ModelSpec> thesis_specs();

}  // namespace flexframe
