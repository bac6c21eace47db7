#include "models/registry.hpp"

#include <cmath>
#include <set>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

bool ParamRange::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (!(x <= hi)) return false;
  return !whole || x == std::floor(x);
}

std::string ParamRange::rule() const {
  if (whole) return "must be a whole number from " + exact_text(lo) + " to " + exact_text(hi);
  if (lo_open && lo == 0.0) return "must be a positive finite number at most " + exact_text(hi);
  return std::string("must be a finite number ") + (lo_open ? "above " : "from ") + exact_text(lo) +
         (lo_open ? " and at most " : " to ") + exact_text(hi);
}

std::string ParamRange::interval() const {
  if (whole) return exact_text(lo) + ".." + exact_text(hi) + " whole";
  return (lo_open ? "(" : "[") + exact_text(lo) + ", " + exact_text(hi) + "]";
}

std::string ParamSpec::range_text() const {
  std::string s = range.interval();
  for (const Word& w : words) s += ", " + w.word + " = " + exact_text(w.value);
  return s;
}

double parse_param_value(const ParamSpec& spec, const std::string& text) {
  for (const ParamSpec::Word& w : spec.words)
    if (text == w.word) return w.value;
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why)) {
    std::string words;
    for (const ParamSpec::Word& w : spec.words) words += (words.empty() ? "" : ", ") + w.word;
    throw ParameterError("--set " + spec.name + ": VALUE '" + text + "' " + why +
                         (words.empty() ? "" : " (nor " + words + ")"));
  }
  return v;
}

std::vector<ParamSpec> modal_param_specs() {
  return {{"modes",
           0.0,
           "1",
           "0: the full FE beam; n >= 1: frame_b's 6 static modes and n normal modes "
           "(Craig-Bampton); auto: the fewest meeting mode_tol",
           ParamRange::count(-1, 6000),
           {{"auto", -1.0}}},
          {"f_max", 0.0, "Hz",
           "> 0, with modes = 0: a modal beam keeping every normal mode (frame_b held) up to f_max",
           ParamRange::between(0.0, 1e9)},
          {"quasi_static", 0.0, "1",
           "1, with modes = 0: the interior's axial and torsion dofs condensed statically (no "
           "dynamics of their own)",
           ParamRange::count(0, 1)},
          {"mode_tol", kDefaultModeTol, "1",
           "modes = auto: the target of its two truncation estimates (static correction, "
           "frequency), relative",
           ParamRange::between(1e-12, 0.5)}};
}

ModalChoice modal_choice(const ParamValues& p) {
  ModalChoice c;
  c.modes = p.count("modes");
  c.f_max = p("f_max");
  c.mode_tol = p("mode_tol");
  c.quasi_static = p.count("quasi_static") == 1;
  const std::string modes = c.modes == -1 ? "auto" : std::to_string(c.modes);
  if (c.f_max != 0.0 && c.modes != 0)
    p.reject("f_max",
             "is a choice of modes of its own: give it with modes = 0 (modes = " + modes + ")");
  if (c.mode_tol != kDefaultModeTol && c.modes != -1)
    p.reject("mode_tol", "applies to modes = auto only (modes = " + modes + ")");
  return c;
}

double ParamValues::operator()(const std::string& name) const {
  auto it = v_.find(name);
  if (it == v_.end()) throw ParameterError(name + ": the model declares no such parameter");
  return it->second;
}

void ParamValues::reject(const std::string& name, const std::string& rule) const {
  throw ParameterError(model_ + "." + name + ": " + rule + " (got " + exact_text((*this)(name)) +
                       ")");
}

SolverOptions rigid_model_defaults(double t_end, double dt_out) {
  SolverOptions o;
  o.t_end = t_end;
  o.dt_out = dt_out;
  o.rtol = 1e-9;
  o.atol = 1e-11;  // 1e-2·rtol, written out so that `params` shows 1e-11
  return o;
}

const std::vector<ModelSpec>& models() {
  static const std::vector<ModelSpec> all = [] {
    std::vector<ModelSpec> m = {pendulum_spec(), reversed_pendulum_spec(), free_fall_spec(),
                                sliding_mass_spec(), pendulum_chain_spec()};
    for (ModelSpec& s : thesis_specs()) m.push_back(std::move(s));
    m.push_back(end_moment_beam_spec());
    m.push_back(spin_up_spec());
    m.push_back(stiff_beam_tip_load_spec());
    for (ModelSpec& s : loop_specs()) m.push_back(std::move(s));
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
  std::set<std::string> given;
  for (const auto& [name, value] : sets) {
    if (!v.count(name)) {
      std::string valid;
      for (const ParamSpec& p : spec.params) valid += (valid.empty() ? "" : ", ") + p.name;
      throw ParameterError(spec.name + "." + name + ": no such parameter; valid: " +
                           (valid.empty() ? std::string("none") : valid));
    }
    if (!given.insert(name).second)
      throw ParameterError(spec.name + "." + name + ": set twice (" + exact_text(v[name]) +
                           " and " + exact_text(value) + "); give each parameter once");
    v[name] = value;
  }
  // defaults are checked too: a default outside its own range is a bug in the model
  for (const ParamSpec& p : spec.params)
    if (!p.range.contains(v[p.name]))
      throw ParameterError(spec.name + "." + p.name + ": " + p.range.rule() +
                           (p.words.empty() ? "" : " or " + p.words[0].word) +
                           (p.unit == "1" ? "" : " [" + p.unit + "]") + " (got " +
                           exact_text(v[p.name]) + ")");
  return ParamValues(spec.name, std::move(v));
}

std::unique_ptr<Model> build_model(const ModelSpec& spec, const ParamValues& values) {
  auto model = std::make_unique<Model>();
  spec.build(*model, values);
  return model;
}

}  // namespace flexframe
