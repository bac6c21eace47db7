#include "models/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fe_body.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_rotation.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/components/stiff_beam.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/math.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

using Json = nlohmann::ordered_json;  // keeps the file's order (parameters are listed in it)

// ---- expressions

namespace {

class ExpressionParser {
 public:
  ExpressionParser(const std::string& text,
                   const std::function<bool(const std::string&, double&)>& lookup)
      : s_(text), lookup_(lookup) {}
  double parse() {
    if (s_.size() > 10000) fail("an expression longer than 10000 characters");
    const double v = sum();
    skip();
    if (i_ != s_.size()) fail("unexpected '" + std::string(1, s_[i_]) + "'");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    // a long expression is shown by its start: the message stays one readable line
    const std::string shown = s_.size() > 60 ? s_.substr(0, 57) + "..." : s_;
    throw std::invalid_argument(what + " at character " + std::to_string(i_ + 1) + " of '" + shown +
                                "'");
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  double sum() {
    double v = product();
    for (;;) {
      if (eat('+'))
        v += product();
      else if (eat('-'))
        v -= product();
      else
        return v;
    }
  }
  double product() {
    double v = unary();
    for (;;) {
      if (eat('*'))
        v *= unary();
      else if (eat('/'))
        v /= unary();
      else
        return v;
    }
  }
  double unary() {
    const Depth d(*this);
    if (eat('-')) return -unary();
    if (eat('+')) return unary();
    return power();
  }
  /// Nesting (parentheses, signs, powers) is limited, so that no expression overflows the stack.
  struct Depth {
    explicit Depth(ExpressionParser& p) : p_(p) {
      if (++p_.depth_ > 200) p_.fail("an expression nested more than 200 deep");
    }
    ~Depth() { --p_.depth_; }
    ExpressionParser& p_;
  };
  double power() {
    const double base = atom();
    if (eat('^')) return std::pow(base, unary());  // right-associative, binds tighter than unary
    return base;
  }
  double atom() {
    skip();
    if (eat('(')) {
      const double v = sum();
      if (!eat(')')) fail("missing ')'");
      return v;
    }
    if (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.')) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(s_.substr(i_), &used);
      } catch (const std::exception&) {
        fail("a malformed number");
      }
      i_ += used;
      return v;
    }
    if (i_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) {
      const std::size_t start = i_;
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
        ++i_;
      const std::string name = s_.substr(start, i_ - start);
      if (eat('(')) {
        const double x = sum();
        if (!eat(')')) fail("missing ')' after the argument of " + name);
        static const std::map<std::string, double (*)(double)> functions = {
            {"sin", [](double a) { return std::sin(a); }},
            {"cos", [](double a) { return std::cos(a); }},
            {"tan", [](double a) { return std::tan(a); }},
            {"sqrt", [](double a) { return std::sqrt(a); }},
            {"abs", [](double a) { return std::abs(a); }},
            {"exp", [](double a) { return std::exp(a); }},
            {"log", [](double a) { return std::log(a); }}};
        const auto f = functions.find(name);
        if (f == functions.end())
          fail("unknown function " + name + " (functions: sin cos tan sqrt abs exp log)");
        return f->second(x);
      }
      double v = 0.0;
      if (lookup_(name, v)) return v;
      if (name == "pi") return 3.14159265358979323846;
      i_ = start;
      fail("unknown name '" + name + "'");
    }
    fail(i_ < s_.size() ? "unexpected '" + std::string(1, s_[i_]) + "'" : "a missing value");
  }
  const std::string& s_;
  const std::function<bool(const std::string&, double&)>& lookup_;
  std::size_t i_ = 0;
  int depth_ = 0;
};

}  // namespace

double evaluate_expression(const std::string& text,
                           const std::function<bool(const std::string&, double&)>& lookup) {
  return ExpressionParser(text, lookup).parse();
}

// ---- reading a scene

namespace {

/// A JSON path (RFC 6901) and the file it is in, for messages.
struct Where {
  const std::string* file;
  std::string path;
  Where operator/(const std::string& key) const { return {file, path + "/" + key}; }
  Where operator/(std::size_t index) const { return {file, path + "/" + std::to_string(index)}; }
  [[noreturn]] void fail(const std::string& what) const {
    throw ModelError(*file + ":" + (path.empty() ? "/" : path) + ": " + what);
  }
  [[noreturn]] void bad_value(const std::string& what) const {
    throw ParameterError(*file + ":" + (path.empty() ? "/" : path) + ": " + what);
  }
};

std::string type_name(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean (" + v.dump() + ")";
    case Json::value_t::string:
      return "a string (" + v.dump() + ")";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      return "a number (" + v.dump() + ")";
  }
}

std::string joined_keys(const std::vector<std::string>& keys) {
  return join(keys, ", ");
}

/// Letters, digits and _, not starting with a digit, not empty.
bool identifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

/// Refuses keys of `obj` that are not in `allowed`, and missing `required` ones.
void check_keys(const Json& obj, const Where& at, const std::string& what,
                const std::vector<std::string>& allowed,
                const std::vector<std::string>& required = {}) {
  if (!obj.is_object()) at.fail("must be an object (" + what + "), got " + type_name(obj));
  for (const auto& [key, value] : obj.items()) {
    (void)value;
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      (at / key).fail("unknown key '" + key + "' of " + what + "; it takes " +
                      joined_keys(allowed));
  }
  for (const std::string& key : required)
    if (!obj.contains(key)) at.fail(what + " needs '" + key + "'");
}

/// What a number must be, beyond finite.
enum class Rule { kAny, kPositive, kNonNegative, kCount };

/// Reads values of one build: numbers, or expressions of the scene's parameters.
class Reader {
 public:
  Reader(const ParamValues& p, const std::vector<std::string>& names) : p_(p), names_(names) {}

  double number(const Json& v, const Where& at, Rule rule = Rule::kAny) const {
    double x = 0.0;
    if (v.is_number()) {
      x = v.get<double>();
    } else if (v.is_string()) {
      try {
        x = evaluate_expression(v.get<std::string>(), [&](const std::string& n, double& out) {
          if (std::find(names_.begin(), names_.end(), n) == names_.end()) return false;
          out = p_(n);
          return true;
        });
      } catch (const std::invalid_argument& e) {
        at.fail(std::string(e.what()) + "; the scene's parameters are " + joined_keys(names_));
      }
    } else {
      at.fail("must be a number or an expression of the scene's parameters, got " + type_name(v));
    }
    const std::string got =
        ", got " + exact_text(x) + (v.is_string() ? " from '" + v.get<std::string>() + "'" : "");
    if (!std::isfinite(x)) at.bad_value("must be finite" + got);
    if (rule == Rule::kPositive && !(x > 0.0)) at.bad_value("must be > 0" + got);
    if (rule == Rule::kNonNegative && !(x >= 0.0)) at.bad_value("must be >= 0" + got);
    if (rule == Rule::kCount && !(x >= 1.0 && x == std::floor(x) && x <= 1e6))
      at.bad_value("must be a whole number >= 1" + got);
    return x;
  }
  int count(const Json& v, const Where& at) const {
    return static_cast<int>(number(v, at, Rule::kCount));
  }
  bool flag(const Json& v, const Where& at) const {
    if (v.is_boolean()) return v.get<bool>();
    const double x = number(v, at);
    if (x != 0.0 && x != 1.0) at.bad_value("must be true, false, 0 or 1, got " + exact_text(x));
    return x == 1.0;
  }
  Vec3d vec3(const Json& v, const Where& at) const {
    if (!v.is_array() || v.size() != 3)
      at.fail("must be an array of 3 numbers, got " +
              (v.is_array() ? "an array of " + std::to_string(v.size()) : type_name(v)));
    return Vec3d(number(v[0], at / 0), number(v[1], at / 1), number(v[2], at / 2));
  }
  /// A 3×3 matrix as three rows, or a diagonal as 3 numbers when `diagonal_ok`.
  Mat3d mat3(const Json& v, const Where& at, bool diagonal_ok) const {
    if (v.is_array() && v.size() == 3 && !v[0].is_array()) {
      if (!diagonal_ok) at.fail("must be 3 rows of 3 numbers");
      return vec3(v, at).asDiagonal();
    }
    if (!v.is_array() || v.size() != 3)
      at.fail(std::string("must be 3 rows of 3 numbers") + (diagonal_ok ? " or a diagonal" : "") +
              ", got " + type_name(v));
    Mat3d m;
    for (std::size_t i = 0; i < 3; ++i) m.row(i) = vec3(v[i], at / i).transpose();
    return m;
  }
  /// An orientation: T (world -> frame) as 3 rows, or {"axis": [...], "angle": φ} for a frame
  /// turned by φ [rad] about the world axis.
  Mat3d orientation(const Json& v, const Where& at) const {
    if (v.is_object()) {
      check_keys(v, at, "an orientation", {"axis", "angle"}, {"axis", "angle"});
      const Vec3d axis = vec3(v["axis"], at / "axis");
      if (!(axis.norm() > 1e-12)) (at / "axis").bad_value("must not be zero");
      return axis_rotation(axis.normalized(), number(v["angle"], at / "angle"));
    }
    return mat3(v, at, false);
  }
  TimeFunction time_function(const Json& v, const Where& at) const {
    if (!v.is_object()) return TimeFunction::constant(number(v, at));
    if (v.size() != 1)
      at.fail(
          "a time function is one of {\"constant\": c}, {\"step\": {...}}, {\"ramp\": {...}}, "
          "{\"sine\": {...}}, {\"spin_up\": {...}}");
    const std::string kind = v.begin().key();
    const Json& a = v.begin().value();
    const Where w = at / kind;
    auto get = [&](const char* key, double fallback, Rule rule = Rule::kAny) {
      return a.contains(key) ? number(a[key], w / key, rule) : fallback;
    };
    if (kind == "constant") return TimeFunction::constant(number(a, w));
    if (kind == "step") {
      check_keys(a, w, "a step", {"height", "t0", "offset"}, {"height"});
      return TimeFunction::step(get("height", 0), get("t0", 0), get("offset", 0));
    }
    if (kind == "ramp") {
      check_keys(a, w, "a ramp", {"height", "duration", "t0", "offset"}, {"height", "duration"});
      return TimeFunction::ramp(get("height", 0), get("duration", 1, Rule::kPositive), get("t0", 0),
                                get("offset", 0));
    }
    if (kind == "sine") {
      check_keys(a, w, "a sine", {"amplitude", "freq", "phase", "offset", "t0"},
                 {"amplitude", "freq"});
      return TimeFunction::sine(get("amplitude", 0), get("freq", 1, Rule::kPositive),
                                get("phase", 0), get("offset", 0), get("t0", 0));
    }
    if (kind == "spin_up") {
      check_keys(a, w, "a spin-up", {"rate", "duration"}, {"rate", "duration"});
      return TimeFunction::spin_up(get("rate", 0), get("duration", 1, Rule::kPositive));
    }
    w.fail("unknown time function '" + kind + "'; one of constant, step, ramp, sine, spin_up");
  }
  LoadFunctions load(const Json& v, const Where& at) const {
    if (!v.is_array() || v.size() != 3)
      at.fail("must be an array of 3 time functions (numbers, expressions or objects), got " +
              type_name(v));
    return {time_function(v[0], at / 0), time_function(v[1], at / 1), time_function(v[2], at / 2)};
  }

 private:
  const ParamValues& p_;
  const std::vector<std::string>& names_;
};

// ---- the components

/// Reads one parameter if present: `set(reader, value, where)`.
struct Params {
  const Json& obj;
  const Where& at;
  const Reader& r;
  bool has(const char* key) const { return obj.contains(key); }
  const Json& operator[](const char* key) const { return obj[key]; }
  Where operator/(const char* key) const { return at / key; }
  void number(const char* key, double& out, Rule rule = Rule::kAny) const {
    if (has(key)) out = r.number(obj[key], at / key, rule);
  }
  void count(const char* key, int& out) const {
    if (has(key)) out = r.count(obj[key], at / key);
  }
  void flag(const char* key, bool& out) const {
    if (has(key)) out = r.flag(obj[key], at / key);
  }
  void vec3(const char* key, Vec3d& out) const {
    if (has(key)) out = r.vec3(obj[key], at / key);
  }
};

void read_axis(const Params& p, AxisParams& axis) {
  p.number("start", axis.start);
  p.number("rate_start", axis.rate_start);
  p.number("c", axis.c, Rule::kNonNegative);
  p.number("rest", axis.rest);
  p.number("d", axis.d, Rule::kNonNegative);
  if (p.has("drive")) axis.drive = p.r.time_function(p["drive"], p / "drive");
  if (p.has("motion")) axis.motion = p.r.time_function(p["motion"], p / "motion");
}

void read_mass(const Params& p, MassProperties& mass) {
  p.number("m", mass.m, Rule::kPositive);
  p.vec3("r_CM", mass.r_CM);
  if (p.has("I")) mass.I = p.r.mat3(p["I"], p / "I", true);
}

void read_start(const Params& p, RootStart& start) {
  if (!p.has("start")) return;
  const Json& s = p["start"];
  const Where at = p / "start";
  check_keys(s, at, "a start state", {"r_0", "T", "v_0", "w_a"});
  const Params q{s, at, p.r};
  q.vec3("r_0", start.r_0);
  if (q.has("T")) start.T = p.r.orientation(s["T"], at / "T");
  q.vec3("v_0", start.v_0);
  q.vec3("w_a", start.w_a);
}

CrossSection read_section(const Params& p) {
  const Json& s = p["section"];
  const Where at = p / "section";
  if (!s.is_object() || s.size() != 1)
    at.fail(
        "must be one of {\"rectangle\": {\"h\", \"w\"}}, {\"circle\": {\"d\"}}, "
        "{\"square_pipe\": {\"w_o\", \"t\"}}, {\"tube\": {\"d_o\", \"t\"}}, "
        "{\"general\": {\"A\", \"I_y\", \"I_z\", \"K_v\"}}");
  const std::string kind = s.begin().key();
  const Json& a = s.begin().value();
  const Where w = at / kind;
  auto dims = [&](std::vector<std::string> keys) {
    check_keys(a, w, "a " + kind + " section", keys, keys);
    std::vector<double> v;
    for (const std::string& k : keys) v.push_back(p.r.number(a[k], w / k, Rule::kPositive));
    return v;
  };
  if (kind == "rectangle") {
    const auto v = dims({"h", "w"});
    return CrossSection::rectangle(v[0], v[1]);
  }
  if (kind == "circle") return CrossSection::circle(dims({"d"})[0]);
  if (kind == "square_pipe") {
    const auto v = dims({"w_o", "t"});
    return CrossSection::square_pipe(v[0], v[1]);
  }
  if (kind == "tube") {
    const auto v = dims({"d_o", "t"});
    return CrossSection::tube(v[0], v[1]);
  }
  if (kind == "general") {
    const auto v = dims({"A", "I_y", "I_z", "K_v"});
    return CrossSection::general(v[0], v[1], v[2], v[3]);
  }
  w.fail("unknown section '" + kind + "'; one of rectangle, circle, square_pipe, tube, general");
}

void read_beam_spec(const Params& p, BeamSpec& b) {
  p.number("L", b.L, Rule::kPositive);
  p.count("nelm", b.nelm);
  p.number("E", b.E, Rule::kPositive);
  p.number("G", b.G, Rule::kPositive);
  p.number("rho", b.rho, Rule::kPositive);
  if (p.has("section")) b.section = read_section(p);
}

/// modes ("auto", -1 or a whole number), f_max and mode_tol of a modal body (DynBeam, FeBody).
void read_modes(const Params& p, int& modes, double& f_max, double& mode_tol) {
  if (p.has("modes")) {
    const Json& v = p["modes"];
    // "auto", or a value: -1 (a parameter's word auto) or a whole number of modes
    const double m = v.is_string() && v.get<std::string>() == "auto" ? DynBeam::kAutoModes
                                                                     : p.r.number(v, p / "modes");
    if (!(m == DynBeam::kAutoModes || (m >= 0 && m <= 1e6 && m == std::floor(m))))
      (p / "modes").bad_value("must be a whole number >= 0, or auto (-1), got " + exact_text(m));
    modes = static_cast<int>(m);
  }
  const double default_tol = mode_tol;
  p.number("f_max", f_max, Rule::kNonNegative);
  p.number("mode_tol", mode_tol, Rule::kPositive);
  if (mode_tol != default_tol && modes != DynBeam::kAutoModes)
    (p / "mode_tol")
        .bad_value("applies to modes = auto only (modes = " + std::to_string(modes) + "), got " +
                   exact_text(mode_tol));
}

RayleighDamping read_damping(const Params& p) {
  const Json& d = p["damping"];
  const Where at = p / "damping";
  check_keys(d, at, "a damping", {"alpha1", "alpha2", "zeta", "f1", "f2", "material"});
  const Params q{d, at, p.r};
  if (!d.contains("zeta")) {
    RayleighDamping r;
    q.number("alpha1", r.alpha1, Rule::kNonNegative);
    q.number("alpha2", r.alpha2, Rule::kNonNegative);
    return r;
  }
  if (d.contains("alpha1") || d.contains("alpha2"))
    at.fail("give either zeta (with f1, f2 or material) or alpha1 and alpha2, not both");
  const double zeta = p.r.number(d["zeta"], at / "zeta", Rule::kNonNegative);
  if (!d.contains("f1")) at.fail("a damping ratio zeta needs the frequency f1 [Hz]");
  const double f1 = p.r.number(d["f1"], at / "f1", Rule::kPositive);
  bool material = false;
  q.flag("material", material);
  if (material) return RayleighDamping::material(zeta, f1);
  if (!d.contains("f2")) at.fail("Rayleigh damping by ratio needs f2 [Hz] (or material: true)");
  const double f2 = p.r.number(d["f2"], at / "f2", Rule::kPositive);
  if (!(f2 > f1))
    (at / "f2").bad_value("must be greater than f1 = " + exact_text(f1) + " Hz, got " +
                          exact_text(f2));
  return RayleighDamping::from_ratio(zeta, f1, f2);
}

Eigen::VectorXd read_vector(const Params& p, const char* key) {
  const Json& v = p[key];
  if (!v.is_array()) (p / key).fail("must be an array of numbers, got " + type_name(v));
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out(i) = p.r.number(v[i], p / key / i);
  return out;
}

using Factory = std::function<Component&(Model&, const std::string&, const Params&)>;

struct Kind {
  std::vector<std::string> keys;
  Factory make;
};

const std::map<std::string, Kind>& kinds() {
  static const std::map<std::string, Kind> k = {
      {"World",
       {{"g"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          World::Params w;
          p.vec3("g", w.g);
          return m.add<World>(n, w);
        }}},
      {"Fixed",
       {{"r", "T"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Fixed::Params f;
          p.vec3("r", f.r);
          if (p.has("T")) f.T = p.r.orientation(p["T"], p / "T");
          return m.add<Fixed>(n, f);
        }}},
      {"FixedTranslation",
       {{"r_AB"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FixedTranslation::Params f;
          p.vec3("r_AB", f.r_AB);
          return m.add<FixedTranslation>(n, f);
        }}},
      {"FixedRotation",
       {{"r", "n", "angle"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FixedRotation::Params f;
          p.vec3("r", f.r);
          p.vec3("n", f.n);
          p.number("angle", f.angle);
          return m.add<FixedRotation>(n, f);
        }}},
      {"Revolute",
       {{"n", "start", "rate_start", "c", "rest", "d", "drive", "motion"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Revolute::Params j;
          p.vec3("n", j.n);
          read_axis(p, j.axis);
          return m.add<Revolute>(n, j);
        }}},
      {"Prismatic",
       {{"n", "start", "rate_start", "c", "rest", "d", "drive", "motion"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Prismatic::Params j;
          p.vec3("n", j.n);
          read_axis(p, j.axis);
          return m.add<Prismatic>(n, j);
        }}},
      {"RigidBody",
       {{"m", "r_CM", "I", "start"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          RigidBody::Params b;
          read_mass(p, b.mass);
          read_start(p, b.start);
          return m.add<RigidBody>(n, b);
        }}},
      {"BodyShape",
       {{"r_AB", "m", "r_CM", "I", "start"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          BodyShape::Params b;
          p.vec3("r_AB", b.r_AB);
          read_mass(p, b.mass);
          read_start(p, b.start);
          return m.add<BodyShape>(n, b);
        }}},
      {"WorldForce",
       {{"force"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          WorldForce::Params f;
          if (p.has("force")) f.value = p.r.load(p["force"], p / "force");
          return m.add<WorldForce>(n, f);
        }}},
      {"FrameForce",
       {{"force"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FrameForce::Params f;
          if (p.has("force")) f.value = p.r.load(p["force"], p / "force");
          return m.add<FrameForce>(n, f);
        }}},
      {"WorldTorque",
       {{"torque"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          WorldTorque::Params f;
          if (p.has("torque")) f.value = p.r.load(p["torque"], p / "torque");
          return m.add<WorldTorque>(n, f);
        }}},
      {"FrameTorque",
       {{"torque"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FrameTorque::Params f;
          if (p.has("torque")) f.value = p.r.load(p["torque"], p / "torque");
          return m.add<FrameTorque>(n, f);
        }}},
      {"DynBeam",
       {{"L", "nelm", "E", "G", "rho", "section", "damping", "exact_torque_port", "stiffening",
         "segments", "modes", "f_max", "mode_tol", "quasi_static", "q_start", "qd_start", "start"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          DynBeam::Params b;
          read_beam_spec(p, b.beam);
          if (p.has("damping")) b.damping = read_damping(p);
          p.flag("exact_torque_port", b.exact_torque_port);
          p.flag("stiffening", b.stiffening);
          p.count("segments", b.segments);
          read_modes(p, b.modes, b.f_max, b.mode_tol);
          p.flag("quasi_static", b.quasi_static);
          if (p.has("q_start")) b.q_start = read_vector(p, "q_start");
          if (p.has("qd_start")) b.qd_start = read_vector(p, "qd_start");
          read_start(p, b.start);
          return m.add<DynBeam>(n, b);
        }}},
      {"FeBody",
       {{"folder", "damping", "modes", "f_max", "mode_tol", "start"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          if (!p.has("folder") || !p["folder"].is_string())
            (p / "folder")
                .fail(
                    "must be given: the folder of the body's FE files (docs/fe-import.md), "
                    "relative to the scene file");
          FeBody::Params b;
          std::filesystem::path folder = p["folder"].get<std::string>();
          if (folder.is_relative())
            folder = std::filesystem::path(*p.at.file).parent_path() / folder;
          b.folder = folder.lexically_normal().string();
          if (p.has("damping")) b.damping = read_damping(p);
          read_modes(p, b.modes, b.f_max, b.mode_tol);
          read_start(p, b.start);
          return m.add<FeBody>(n, b);
        }}},
      {"StiffBeam",
       {{"L", "nelm", "E", "G", "rho", "section", "alpha2"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          StiffBeam::Params b;
          read_beam_spec(p, b.beam);
          p.number("alpha2", b.alpha2, Rule::kNonNegative);
          return m.add<StiffBeam>(n, b);
        }}},
  };
  return k;
}

std::vector<std::string> kind_names() {
  std::vector<std::string> out;
  for (const auto& [name, kind] : kinds()) {
    (void)kind;
    out.push_back(name);
  }
  return out;
}

/// A parameter declaration: a number (any finite value), or {"value", "unit", "doc", "min",
/// "max", "min_open", "whole", "words"}.
ParamSpec read_param(const std::string& name, const Json& v, const Where& at) {
  if (v.is_number()) {
    return {name, v.get<double>(), "", "", ParamRange::between(-1e300, 1e300)};
  }
  check_keys(v, at, "a parameter",
             {"value", "unit", "doc", "min", "max", "min_open", "whole", "words"}, {"value"});
  auto num = [&](const char* key, double fallback) {
    if (!v.contains(key)) return fallback;
    if (!v[key].is_number()) (at / key).fail("must be a number, got " + type_name(v[key]));
    return v[key].get<double>();
  };
  auto text = [&](const char* key) {
    if (!v.contains(key)) return std::string();
    if (!v[key].is_string()) (at / key).fail("must be a string, got " + type_name(v[key]));
    return v[key].get<std::string>();
  };
  auto boolean = [&](const char* key) {
    if (!v.contains(key)) return false;
    if (!v[key].is_boolean()) (at / key).fail("must be true or false, got " + type_name(v[key]));
    return v[key].get<bool>();
  };
  ParamRange range{num("min", -1e300), num("max", 1e300), boolean("min_open"), boolean("whole")};
  if (!(range.lo <= range.hi)) at.fail("min must not exceed max");
  std::vector<ParamSpec::Word> words;
  if (v.contains("words")) {
    if (!v["words"].is_object())
      (at / "words").fail("must be an object of word: value, e.g. {\"auto\": -1}");
    for (const auto& [word, value] : v["words"].items()) {
      if (!value.is_number()) (at / "words" / word).fail("must be a number");
      if (!identifier(word))
        (at / "words" / word).fail("a word must be an identifier, not a number");
      words.push_back({word, value.get<double>()});
    }
  }
  ParamSpec spec(name, num("value", 0.0), text("unit"), text("doc"), range, words);
  for (const ParamSpec::Word& w : words)
    if (!range.contains(w.value))
      (at / "words" / w.word).bad_value(range.rule() + ", got " + exact_text(w.value));
  if (!range.contains(spec.value))
    (at / "value").bad_value(range.rule() + ", got " + exact_text(spec.value));
  return spec;
}

SolverOptions read_solver(const Json& v, const Where& at) {
  SolverOptions o;
  check_keys(v, at, "the solver settings",
             {"t_start", "t_end", "dt_out", "rtol", "atol", "max_step", "max_steps", "method", "dt",
              "rho_inf"});
  auto num = [&](const char* key, double& out) {
    if (!v.contains(key)) return;
    if (!v[key].is_number()) (at / key).fail("must be a number, got " + type_name(v[key]));
    out = v[key].get<double>();
  };
  num("t_start", o.t_start);
  num("t_end", o.t_end);
  num("dt_out", o.dt_out);
  num("rtol", o.rtol);
  num("atol", o.atol);
  num("max_step", o.max_step);
  double steps = static_cast<double>(o.max_steps);
  num("max_steps", steps);
  if (!(steps >= 1 && steps <= 1e15 && steps == std::floor(steps)))
    (at / "max_steps").bad_value("must be a whole number from 1 to 1e15, got " + exact_text(steps));
  o.max_steps = static_cast<long>(steps);
  num("dt", o.dt);
  num("rho_inf", o.rho_inf);
  if (v.contains("method")) {
    const std::string m = v["method"].is_string() ? v["method"].get<std::string>() : "";
    if (m == "ida")
      o.method = Method::ida;
    else if (m == "genalpha")
      o.method = Method::genalpha;
    else if (m == "rk4")
      o.method = Method::rk4;
    else
      (at / "method")
          .fail("must be \"ida\", \"genalpha\" or \"rk4\", got " + type_name(v["method"]));
  }
  try {
    check_solver_options(o);
  } catch (const ParameterError& e) {
    at.bad_value(e.what());
  }
  return o;
}

/// "comp.frame" -> the frame, or a message naming what exists.
const Frame& find_frame(const Model& m, const Json& v, const Where& at,
                        const std::map<std::string, std::size_t>& index) {
  if (!v.is_string()) at.fail("must be \"component.frame\", got " + type_name(v));
  const std::string s = v.get<std::string>();
  const std::size_t dot = s.rfind('.');
  const std::string comp = dot == std::string::npos ? s : s.substr(0, dot);
  const auto c = index.find(comp);
  if (c == index.end()) {
    std::vector<std::string> names;
    for (const auto& [name, k] : index) {
      (void)k;
      names.push_back(name);
    }
    at.fail("no component '" + comp + "'; the components are " + joined_keys(names));
  }
  const Component& component = *m.components()[c->second];
  std::vector<std::string> frames;
  for (const Frame* f : component.frames()) {
    if (dot != std::string::npos && f->name() == s.substr(dot + 1)) return *f;
    frames.push_back(comp + "." + f->name());
  }
  at.fail("'" + s + "' is not a frame of " + comp + " (" + component.type() + "); its frames are " +
          joined_keys(frames));
}

void build_scene(const Json& scene, const std::string& file, Model& m, const ParamValues& values,
                 const std::vector<std::string>& names) {
  const Reader reader(values, names);
  const Where root{&file, ""};
  std::map<std::string, std::size_t> index;  // component name -> position in the Model
  const Json& components = scene["components"];
  for (std::size_t k = 0; k < components.size(); ++k) {
    const Json& c = components[k];
    const Where at = root / "components" / k;
    check_keys(c, at, "a component", {"name", "type", "params"}, {"name", "type"});
    if (!c["name"].is_string()) (at / "name").fail("must be a string, got " + type_name(c["name"]));
    if (!c["type"].is_string()) (at / "type").fail("must be a string, got " + type_name(c["type"]));
    const std::string name = c["name"].get<std::string>(), type = c["type"].get<std::string>();
    const auto kind = kinds().find(type);
    if (kind == kinds().end())
      (at / "type")
          .fail("unknown component type '" + type + "'; the types are " +
                joined_keys(kind_names()));
    if (index.count(name)) (at / "name").fail("a second component named '" + name + "'");
    static const Json empty = Json::object();
    const Json& params = c.contains("params") ? c["params"] : empty;
    const Where pat = at / "params";
    check_keys(params, pat, type + "'s parameters", kind->second.keys);
    try {
      kind->second.make(m, name, Params{params, pat, reader});
    } catch (const ParameterError& e) {
      if (std::string(e.what()).rfind(file + ":", 0) == 0) throw;  // located already
      pat.bad_value(e.what());  // the component's own check, from its constructor
    } catch (const ModelError& e) {
      const std::string what = e.what();
      if (what.rfind(file + ":", 0) == 0) throw;
      at.fail(what);
    }
    index[name] = m.components().size() - 1;
  }
  std::set<const Frame*> connected;
  if (scene.contains("connections")) {
    const Json& connections = scene["connections"];
    const Where at = root / "connections";
    if (!connections.is_array()) at.fail("must be an array of [\"a.frame\", \"b.frame\"] pairs");
    for (std::size_t k = 0; k < connections.size(); ++k) {
      const Json& pair = connections[k];
      if (!pair.is_array() || pair.size() != 2)
        (at / k).fail("must be a pair [\"a.frame\", \"b.frame\"], got " + type_name(pair));
      const Frame& a = find_frame(m, pair[0], at / k / 0, index);
      const Frame& b = find_frame(m, pair[1], at / k / 1, index);
      try {
        m.connect(a, b);
      } catch (const ModelError& e) {
        (at / k).fail(e.what());
      }
      connected.insert(&a);
      connected.insert(&b);
    }
  }
  // a frame that must be connected and is not: say so here, with the component's place
  for (const auto& [name, k] : index)
    for (const Frame* f : m.components()[k]->frames())
      if (!f->optional() && !connected.count(f))
        (root / "connections")
            .fail(f->path() + " (of /components/" + std::to_string(k) +
                  ") is not connected; add a pair [\"" + f->path() + "\", \"...\"]");
}

}  // namespace

ModelSpec load_scene(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ModelError(path + ": cannot read the scene file: " +
                     (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot read the scene file: " + std::strerror(errno));
  auto scene = std::make_shared<Json>();
  try {
    *scene = Json::parse(in);
  } catch (const Json::exception& e) {  // a syntax error, a number out of range, bad UTF-8
    std::string what = e.what();
    const std::size_t tag = what.find("] ");  // "[json.exception.parse_error.101] parse ..."
    if (what.rfind("[json.exception", 0) == 0 && tag != std::string::npos)
      what = what.substr(tag + 2);
    throw ModelError(path + ": not valid JSON: " + what);
  } catch (const std::exception& e) {
    throw ModelError(path + ": cannot read the scene file: " + e.what());
  }
  const Where root{&path, ""};
  check_keys(*scene, root, "a scene",
             {"flexframe_scene", "name", "description", "parameters", "components", "connections",
              "outputs", "solver"},
             {"flexframe_scene", "components"});
  if (!((*scene)["flexframe_scene"].is_number_integer() && (*scene)["flexframe_scene"] == 1))
    (root / "flexframe_scene")
        .fail("must be 1 (the format's version), got " + type_name((*scene)["flexframe_scene"]));
  ModelSpec spec;
  std::string stem = path.substr(path.find_last_of('/') + 1);
  stem = stem.substr(0, stem.rfind('.'));
  spec.name = stem;
  if (scene->contains("name")) {
    if (!(*scene)["name"].is_string()) (root / "name").fail("must be a string");
    spec.name = (*scene)["name"].get<std::string>();
    if (!identifier(spec.name))
      (root / "name")
          .fail(
              "must be an identifier (letters, digits, _; not starting with a digit): it names "
              "the default result file, got \"" +
              spec.name + "\"");
  }
  if (scene->contains("description")) {
    if (!(*scene)["description"].is_string()) (root / "description").fail("must be a string");
    spec.description = (*scene)["description"].get<std::string>();
  }
  std::vector<std::string> names;
  if (scene->contains("parameters")) {
    const Json& params = (*scene)["parameters"];
    if (!params.is_object()) (root / "parameters").fail("must be an object of name: declaration");
    for (const auto& [name, v] : params.items()) {
      static const std::set<std::string> reserved = {"pi",   "sin", "cos", "tan",
                                                     "sqrt", "abs", "exp", "log"};
      if (!identifier(name) || reserved.count(name))
        (root / "parameters")
            .fail("'" + name +
                  "' cannot be a parameter's name: it must be an identifier (letters, digits, _; "
                  "not starting with a digit) other than pi and the functions");
      spec.params.push_back(read_param(name, v, root / "parameters" / name));
      names.push_back(name);
    }
  }
  if (!(*scene)["components"].is_array() || (*scene)["components"].empty())
    (root / "components").fail("must be a non-empty array of components");
  if (scene->contains("outputs")) {
    const Json& outputs = (*scene)["outputs"];
    if (!outputs.is_array()) (root / "outputs").fail("must be an array of name patterns");
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (!outputs[k].is_string()) (root / "outputs" / k).fail("must be a string");
      spec.outputs.push_back(outputs[k].get<std::string>());
    }
  }
  if (scene->contains("solver")) spec.defaults = read_solver((*scene)["solver"], root / "solver");
  spec.build = [scene, path, names](Model& m, const ParamValues& values) {
    build_scene(*scene, path, m, values, names);
  };
  return spec;
}

const ModelSpec& find_model_or_scene(const std::string& name) {
  const bool json = name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0;
  if (!json) return find_model(name);
  // loaded once per process: a command builds a scene's model once or a few times (bench)
  static std::map<std::string, std::unique_ptr<ModelSpec>> loaded;
  auto& spec = loaded[name];
  if (!spec) spec = std::make_unique<ModelSpec>(load_scene(name));
  return *spec;
}

}  // namespace flexframe
