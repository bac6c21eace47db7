// models/registry.hpp — named scene builders with documented parameters.
//
// Every parameter declares the range it may take (ParamRange). Values enter through
// resolve_params(), which checks them against that range once, naming the model, the parameter,
// the value and the rule; builders then trust what they read.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/core/model.hpp"
#include "flexframe/solver/ida_solver.hpp"

namespace flexframe {

/// The values a parameter may take: always finite, inside [lo, hi] (lo excluded when
/// `lo_open`), and a whole number when `whole`.
struct ParamRange {
  double lo, hi;
  bool lo_open = false;
  bool whole = false;
  /// x > 0 and x <= hi (lengths, masses, moduli, frequencies).
  static ParamRange positive(double hi) { return {0.0, hi, true, false}; }
  /// lo <= x <= hi.
  static ParamRange between(double lo, double hi) { return {lo, hi, false, false}; }
  /// A whole number lo..hi (counts).
  static ParamRange count(int lo, int hi) { return {double(lo), double(hi), false, true}; }
  bool contains(double x) const;
  /// The rule in words, e.g. "must be a positive finite number at most 1e+06".
  std::string rule() const;
  /// The range as an interval: "(0, 1000]", "[-360, 360]", "1..1000 whole".
  std::string interval() const;
};

struct ParamSpec {
  /// A word that `--set` accepts for the parameter, standing for a value inside its range
  /// (`modes=auto` for −1).
  struct Word {
    std::string word;
    double value;
  };
  ParamSpec(std::string name, double value, std::string unit, std::string doc, ParamRange range,
            std::vector<Word> words = {})
      : name(std::move(name)),
        value(value),
        unit(std::move(unit)),
        doc(std::move(doc)),
        range(range),
        words(std::move(words)) {}
  std::string name;
  double value;  ///< default
  std::string unit;
  std::string doc;  ///< one line of meaning
  ParamRange range;
  std::vector<Word> words;
  /// The range and the words: "-1..6000 whole, auto = -1".
  std::string range_text() const;
};

/// Parameter values of one build, by name; checked against their ranges by resolve_params().
class ParamValues {
 public:
  ParamValues(std::string model, std::map<std::string, double> v)
      : model_(std::move(model)), v_(std::move(v)) {}
  /// @throws ParameterError for a name the model does not declare (a bug in the builder).
  double operator()(const std::string& name) const;
  /// A count parameter (declared with ParamRange::count) as an int.
  int count(const std::string& name) const { return static_cast<int>((*this)(name)); }
  /// For rules that join several parameters (f1 < f2): throws ParameterError shaped
  /// "<model>.<name>: <rule> (got <value>)".
  [[noreturn]] void reject(const std::string& name, const std::string& rule) const;

 private:
  std::string model_;
  std::map<std::string, double> v_;
};

struct ModelSpec {
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  SolverOptions defaults;  ///< suggested t_end, dt_out, tolerances
  std::function<void(Model&, const ParamValues&)> build;
  /// The outputs `run` records when --vars is not given (a scene's "outputs"); empty: all.
  std::vector<std::string> outputs = {};
};

/// Default solver options of a rigid model. The rule: rtol = 1e-9 and atol = 1e-2·rtol, i.e.
/// states (lengths in m, angles in rad) are resolved relatively down to 1 cm or 0.01 rad and
/// absolutely below. BDF's energy error grows like rtol (a 10 s pendulum run drifts about 25·rtol
/// of m·g·L), so 1e-9 keeps every conservative rigid model's energy within 1e-6 of its scale over
/// its default run, and a pendulum released at 179.9° below its 1.5e-5·m·g·L margin; a
/// rigid model runs in milliseconds, so the accuracy is cheap
/// (tests/models/default_tolerance_test.cpp).
SolverOptions rigid_model_defaults(double t_end, double dt_out);

/// The modal-beam parameters of every beam model: `modes` (0: the full FE beam; n; or `auto`),
/// `f_max` [Hz], `quasi_static` and `mode_tol` (flexframe/components/dyn_beam.hpp,
/// flexframe/components/modal.hpp).
std::vector<ParamSpec> modal_param_specs();
/// Those parameters' values, checked together: f_max only with modes = 0, a mode_tol other than
/// its default only with modes = auto. `modes` is DynBeam::kAutoModes (−1) for auto.
/// mode_tol's default, as DynBeam::Params has it.
inline constexpr double kDefaultModeTol = 1e-3;
struct ModalChoice {
  int modes = 0;
  double f_max = 0.0, mode_tol = kDefaultModeTol;
  bool quasi_static = false;
};
ModalChoice modal_choice(const ParamValues& p);

/// The value of `text` for parameter `spec`: one of its words, or a number.
/// @throws ParameterError naming the parameter and what it accepts ("--set modes: VALUE 'x' is
///   not a number (nor auto)").
double parse_param_value(const ParamSpec& spec, const std::string& text);

/// Every registered model, in the order `flexframe list` shows them.
const std::vector<ModelSpec>& models();
/// @throws ModelError naming the registered models if `name` is not one of them.
const ModelSpec& find_model(const std::string& name);
/// Defaults overridden by `sets` ({name, value} pairs).
/// @throws ParameterError for unknown names (listing the valid ones), a name given twice, or a
///   value outside its range: "Pendulum.L: must be a positive finite number at most 1e+06 [m]
///   (got -1)".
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
ModelSpec spin_up_spec();
/// StiffBeamTipLoad (models/stiff_beam_load.cpp).
ModelSpec stiff_beam_tip_load_spec();
/// The thesis models, their Reversed and Flipped variants, FreeBeam and the chains.
std::vector<ModelSpec> thesis_specs();
/// The closed-loop models (models/loops.cpp): ClampedClampedBeam, BeamPrescribedBothEnds,
/// RigidFourBar, FlexibleSliderCrank and Reversed variants.
std::vector<ModelSpec> loop_specs();
/// The beam models' parameters (models/thesis.cpp). `modern` chooses the defaults of
/// `material_damping` and `exact_port`: 0 for the seven thesis tests and their Reversed
/// variants (the thesis's Rayleigh damping and torque port), 1 for every other beam model.
std::vector<ParamSpec> beam_params(bool modern);
/// A DynBeam from those parameters, of length factor·L and nelm elements (0: the `nelm` given).
DynBeam::Params beam_from(const ParamValues& p, double length_factor = 1.0, int nelm = 0);
/// The damping those parameters choose: `material_damping`, `zeta`, `f1` and `f2`.
RayleighDamping beam_damping(const ParamValues& p);
/// The thesis beam under an end moment that bends it into a quarter circle (models/thesis.cpp).
ModelSpec end_moment_beam_spec();

}  // namespace flexframe
