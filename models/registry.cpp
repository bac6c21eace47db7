#include "models/registry.hpp"

#include "core/errors.hpp"

namespace flexframe {

double ParamValues::operator()(const std::string& name) const {
  auto it = v_.find(name);
  if (it == v_.end()) throw ParameterError(name + ": the model declares no such parameter");
  return it->second;
}

const std::vector<ModelSpec>& models() {
  static const std::vector<ModelSpec> all = [] {
    std::vector<ModelSpec> m = {pendulum_spec(), reversed_pendulum_spec(), free_fall_spec(),
                                sliding_mass_spec(), pendulum_chain_spec()};
    for (ModelSpec& s : thesis_specs()) m.push_back(std::move(s));
    return m;
  }();
  return all;
}

const ModelSpec& find_model(const std::string& name) {
  std::string names;
  for (const ModelSpec& m : models()) {
    if (m.name == name) return m;
    names += (names.empty() ? "" : ", ") + m.name;
  }
  throw ModelError("'" + name + "': no such model; the models are " + names);
}

ParamValues resolve_params(const ModelSpec& spec,
                           const std::vector<std::pair<std::string, double>>& sets) {
  std::map<std::string, double> v;
  for (const ParamSpec& p : spec.params) v[p.name] = p.value;
  for (const auto& [name, value] : sets) {
    if (!v.count(name)) {
      std::string valid;
      for (const ParamSpec& p : spec.params) valid += (valid.empty() ? "" : ", ") + p.name;
      throw ParameterError(spec.name + "." + name + ": no such parameter; valid: " +
                           (valid.empty() ? std::string("none") : valid));
    }
    v[name] = value;
  }
  return ParamValues(std::move(v));
}

std::unique_ptr<Model> build_model(const ModelSpec& spec, const ParamValues& values) {
  auto model = std::make_unique<Model>();
  spec.build(*model, values);
  return model;
}

}  // namespace flexframe
