#include "models/scene.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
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

/// The longest expression read [bytes]: a value of a scene is one line of arithmetic.
constexpr std::size_t kMaxExpressionLength = 10000;

/// The deepest nesting of an expression: parentheses, signs, powers and function arguments
/// together. The parser below recurses once per level, about 0.2 KiB of stack each in a Release
/// build, so 64 levels need some 13 KiB, within even a small thread's stack (a test reads a
/// scene at this depth on 128 KiB), and ten times what a written value needs.
constexpr int kMaxExpressionDepth = 64;

class ExpressionParser {
 public:
  ExpressionParser(const std::string& text,
                   const std::function<bool(const std::string&, double&)>& lookup)
      : s_(text), lookup_(lookup) {}
  double parse() {
    if (s_.size() > kMaxExpressionLength)
      fail("an expression longer than " + std::to_string(kMaxExpressionLength) + " characters");
    const double v = sum();
    skip();
    if (i_ != s_.size()) fail_unexpected();
    return v;
  }

 private:
  // The grammar, one function per rule:
  //   sum = product {(+|-) product}     product = unary {(*|/) unary}
  //   unary = (-|+) unary | power       power = atom [^ unary]   (right-associative)
  //   atom = ( sum ) | number | name | function ( sum )
  // Only these recurse; they build no text of their own, so that each level's stack frame
  // stays small: the messages are made in the fail_ functions, numbers and names are read in
  // number() and named(), kept out of line.
  [[noreturn]] void fail(const std::string& what) const {
    // shown by its start when long: the message stays one readable line
    throw std::invalid_argument(what + " at character " + std::to_string(i_ + 1) + " of '" +
                                printable(s_, 60) + "'");
  }
  [[noreturn, gnu::noinline]] void fail_unexpected() const {
    fail(i_ < s_.size() ? "unexpected '" + printable(s_.substr(i_, 1)) + "'" : "a missing value");
  }
  [[noreturn, gnu::noinline]] void fail_depth() const {
    fail("an expression nested more than " + std::to_string(kMaxExpressionDepth) + " deep");
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  unsigned char next() const { return i_ < s_.size() ? static_cast<unsigned char>(s_[i_]) : 0; }
  bool at_digit() const { return std::isdigit(next()) != 0; }
  bool at_name_start() const { return std::isalpha(next()) != 0 || next() == '_'; }
  bool at_name_char() const { return std::isalnum(next()) != 0 || next() == '_'; }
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
  /// Counts the nesting: every level passes through unary().
  struct Depth {
    explicit Depth(ExpressionParser& p) : p_(p) {
      if (++p_.depth_ > kMaxExpressionDepth) p_.fail_depth();
    }
    ~Depth() { --p_.depth_; }
    ExpressionParser& p_;
  };
  double power() {
    const double base = atom();
    if (eat('^')) return std::pow(base, unary());  // binds tighter than unary minus: -L^2 = -(L²)
    return base;
  }
  double atom() {
    skip();
    if (eat('(')) {
      const double v = sum();
      if (!eat(')')) fail_missing(nullptr);
      return v;
    }
    if (at_digit() || next() == '.') return number();
    if (at_name_start()) return named();
    fail_unexpected();
  }
  [[noreturn, gnu::noinline]] void fail_missing(const std::string* function) const {
    fail(function ? "missing ')' after the argument of " + *function : "missing ')'");
  }
  /// digits [. digits] [(e|E) [+|-] digits], at least one digit before the exponent; nothing
  /// else (no hexadecimal, no inf or nan).
  [[gnu::noinline]] double number() {
    const std::size_t start = i_;
    auto digits = [&] {
      const std::size_t from = i_;
      while (at_digit()) ++i_;
      return i_ > from;
    };
    bool any = digits();
    if (next() == '.') ++i_, any = digits() || any;
    if (!any) fail("a malformed number");
    if (next() == 'e' || next() == 'E') {
      ++i_;
      if (next() == '+' || next() == '-') ++i_;
      if (!digits()) fail("a malformed number (an exponent needs digits)");
    }
    double v = 0.0;
    std::string why;
    if (!parse_number(s_.substr(start, i_ - start), v, why)) {
      i_ = start;
      fail("a number that " + why);
    }
    return v;
  }
  /// A parameter, pi, or a function applied to a parenthesised argument.
  [[gnu::noinline]] double named() {
    const std::size_t start = i_;
    while (at_name_char()) ++i_;
    const std::string name = s_.substr(start, i_ - start);
    if (eat('(')) {
      const double x = sum();
      if (!eat(')')) fail_missing(&name);
      static const std::map<std::string, double (*)(double)> functions = {
          {"sin", [](double a) { return std::sin(a); }},
          {"cos", [](double a) { return std::cos(a); }},
          {"tan", [](double a) { return std::tan(a); }},
          {"sqrt", [](double a) { return std::sqrt(a); }},
          {"abs", [](double a) { return std::abs(a); }},
          {"exp", [](double a) { return std::exp(a); }},
          {"log", [](double a) { return std::log(a); }}};
      const auto f = functions.find(name);
      if (f == functions.end()) {
        i_ = start;
        fail("unknown function " + printable(name, 60) +
             " (functions: sin cos tan sqrt abs exp log)");
      }
      return f->second(x);
    }
    double v = 0.0;
    if (lookup_(name, v)) return v;
    if (name == "pi") return 3.14159265358979323846;
    i_ = start;
    fail("unknown name '" + printable(name, 60) + "'");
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

/// The most a message shows of the whole of it [bytes]: every string from the file in it is cut
/// to a few hundred bytes already, so this only bounds the lists (keys, components, frames).
constexpr std::size_t kMessageBytes = 4000;
/// The longest name (of the scene, a component, a parameter, a word, an output pattern)
/// [bytes]: names make up output names, result columns and command-line words, which stay
/// readable at a few dozen characters; 200 leaves room for generated names.
constexpr std::size_t kMaxNameBytes = 200;

/// A JSON path (RFC 6901) and the file it is in, for messages.
struct Where {
  const std::string* file;  ///< as given: a message shows it through printable()
  std::string path;
  /// A key as a path segment: ~ and / escaped as RFC 6901 has it, and shown printable and cut
  /// (a key worth showing is short; an unknown key of 10 kB is shown by its start).
  Where operator/(const std::string& key) const {
    std::string segment;
    for (char c : key)
      segment += c == '~' ? std::string("~0") : c == '/' ? "~1" : std::string(1, c);
    return {file, path + "/" + printable(segment, 100)};
  }
  Where operator/(std::size_t index) const { return {file, path + "/" + std::to_string(index)}; }
  /// "<file>:<path>: <what>", every control character escaped (also those of messages from a
  /// component, which may quote its own files).
  std::string message(const std::string& what) const {
    return printable(*file + ":" + (path.empty() ? "/" : path) + ": " + what, kMessageBytes);
  }
  /// Whether `what` is a message of this file already (it starts with the file's name).
  bool located(const std::string& what) const {
    return what.rfind(printable(*file, kMessageBytes) + ":", 0) == 0;
  }
  [[noreturn]] void fail(const std::string& what) const { throw ModelError(message(what)); }
  [[noreturn]] void bad_value(const std::string& what) const {
    throw ParameterError(message(what));
  }
};

/// A string of the file in a message: quoted, printable and cut to 100 bytes.
std::string quote_text(const std::string& s) {
  return "'" + printable(s, 100) + "'";
}

std::string type_name(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean (" + v.dump() + ")";
    case Json::value_t::string:
      return "a string (\"" + printable(v.get_ref<const std::string&>(), 100) + "\")";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      return "a number (" + v.dump() + ")";
  }
}

std::string joined_keys(const std::vector<std::string>& keys) {
  std::vector<std::string> shown;
  for (const std::string& k : keys) shown.push_back(printable(k, 100));
  return join(shown, ", ", 50);
}

/// Letters, digits and _, not starting with a digit, 1 to kMaxNameBytes bytes: a name that can
/// stand in an output name, a result column and a command line, with nothing to escape.
bool identifier(const std::string& s) {
  if (s.empty() || s.size() > kMaxNameBytes || std::isdigit(static_cast<unsigned char>(s[0])))
    return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}
const std::string kIdentifierRule =
    "an identifier (letters, digits, _; not starting with a digit; at most " +
    std::to_string(kMaxNameBytes) + " bytes)";

/// Refuses keys of `obj` that are not in `allowed`, and missing `required` ones.
void check_keys(const Json& obj, const Where& at, const std::string& what,
                const std::vector<std::string>& allowed,
                const std::vector<std::string>& required = {}) {
  if (!obj.is_object()) at.fail("must be an object (" + what + "), got " + type_name(obj));
  for (const auto& [key, value] : obj.items()) {
    (void)value;
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      (at / key).fail("unknown key " + quote_text(key) + " of " + what + "; it takes " +
                      joined_keys(allowed));
  }
  for (const std::string& key : required)
    if (!obj.contains(key)) at.fail(what + " needs '" + key + "'");
}

/// A kind of scene value: the range it may take and its unit. Each range is the one the named
/// models declare for the same quantity (models/pendulum.cpp, free_fall.cpp, thesis.cpp, ...),
/// or follows from those: wide enough for a watch and for a crane, narrow enough that nothing
/// in the model's equations overflows, underflows or drowns the rest in rounding. The reasons
/// are in docs/scene-format.md, "Ranges".
struct Quantity {
  ParamRange range;
  const char* unit;
};

const Quantity kPosition{ParamRange::between(-1e3, 1e3), "m"};      // coordinates, offsets
const Quantity kBeamLength{ParamRange::between(1e-6, 1e3), "m"};    // DynBeam, StiffBeam L
const Quantity kSectionSize{ParamRange::between(1e-6, 10.0), "m"};  // h, w, d, w_o, d_o, t
const Quantity kArea{ParamRange::between(1e-12, 1e2), "m2"};        // (1e-6 m)² .. (10 m)²
const Quantity kAreaMoment{ParamRange::between(1e-24, 1e4), "m4"};  // (1e-6 m)⁴ .. (10 m)⁴
const Quantity kModulus{ParamRange::between(1.0, 1e13), "Pa"};      // E, G
const Quantity kDensity{ParamRange::between(1e-3, 1e5), "kg/m3"};   // rho
const Quantity kMass{ParamRange::between(1e-9, 1e6), "kg"};         // m
const Quantity kInertia{ParamRange::between(-1e6, 1e6), "kg.m2"};   // entries of I
const Quantity kAngle{ParamRange::between(-1e3, 1e3), "rad"};       // angles, phases
const Quantity kSpeed{ParamRange::between(-1e4, 1e4), "m/s"};       // v_0, a slider's rate
const Quantity kSpin{ParamRange::between(-1e4, 1e4), "rad/s"};      // w_a, a hinge's rate
const Quantity kDirection{ParamRange::between(-1e6, 1e6), "1"};     // axes, normalised
const Quantity kRotation{ParamRange::between(-1.0 - 1e-9, 1.0 + 1e-9), "1"};  // entries of T
const Quantity kGravity{ParamRange::between(-1e3, 1e3), "m/s2"};              // g
const Quantity kForce{ParamRange::between(-1e9, 1e9), "N"};        // loads, slider drives
const Quantity kTorque{ParamRange::between(-1e9, 1e9), "N.m"};     // loads, hinge drives
const Quantity kForceRate{ParamRange::between(-1e9, 1e9), "N/s"};  // a load's spin_up rate
const Quantity kTorqueRate{ParamRange::between(-1e9, 1e9), "N.m/s"};
const Quantity kLinearSpring{ParamRange::between(0.0, 1e12), "N/m"};  // c
const Quantity kAngularSpring{ParamRange::between(0.0, 1e12), "N.m/rad"};
const Quantity kLinearDamper{ParamRange::between(0.0, 1e9), "N.s/m"};  // d
const Quantity kAngularDamper{ParamRange::between(0.0, 1e9), "N.m.s/rad"};
const Quantity kTime{ParamRange::between(-1e6, 1e6), "s"};          // t0
const Quantity kDuration{ParamRange::between(1e-9, 1e6), "s"};      // ramp, spin_up
const Quantity kFrequency{ParamRange::positive(1e6), "Hz"};         // a sine's freq
const Quantity kModeFrequency{ParamRange::positive(1e9), "Hz"};     // damping f1, f2
const Quantity kMaxFrequency{ParamRange::between(0.0, 1e9), "Hz"};  // f_max
const Quantity kModeTol{ParamRange::between(1e-12, 0.5), "1"};
const Quantity kZeta{ParamRange::between(0.0, 10.0), "1"};
const Quantity kAlpha1{ParamRange::between(0.0, 1e6), "1/s"};
const Quantity kAlpha2{ParamRange::between(0.0, 1e3), "s"};
const Quantity kCount{ParamRange::count(1, 1000), "1"};                         // nelm, segments
const Quantity kElasticCoordinate{ParamRange::between(-1e3, 1e3), "m or rad"};  // q_start
const Quantity kElasticRate{ParamRange::between(-1e4, 1e4), "m/s or rad/s"};    // qd_start

/// What a time function's values are, and their rate (a spin_up's).
struct Signal {
  const Quantity& value;
  const Quantity& rate;
};
const Signal kForceSignal{kForce, kForceRate};
const Signal kTorqueSignal{kTorque, kTorqueRate};

/// Reads values of one build: numbers, or expressions of the scene's parameters.
class Reader {
 public:
  Reader(const ParamValues& p, const std::vector<std::string>& names) : p_(p), names_(names) {}

  /// A number or an expression, inside the range of `q`.
  double number(const Json& v, const Where& at, const Quantity& q) const {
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
        at.fail(std::string(e.what()) + "; the scene's parameters are " +
                (names_.empty() ? std::string("none") : joined_keys(names_)));
      }
    } else {
      at.fail("must be a number or an expression of the scene's parameters, got " + type_name(v));
    }
    if (!q.range.contains(x))
      at.bad_value(q.range.rule() +
                   (q.unit == std::string("1") ? "" : std::string(" [") + q.unit + "]") + ", got " +
                   exact_text(x) +
                   (v.is_string() ? " from " + quote_text(v.get<std::string>()) : ""));
    return x;
  }
  int count(const Json& v, const Where& at, const Quantity& q = kCount) const {
    return static_cast<int>(number(v, at, q));  // whole and within int: the range says so
  }
  bool flag(const Json& v, const Where& at) const {
    if (v.is_boolean()) return v.get<bool>();
    const double x = number(v, at, {ParamRange::between(-1e300, 1e300), "1"});
    if (x != 0.0 && x != 1.0) at.bad_value("must be true, false, 0 or 1, got " + exact_text(x));
    return x == 1.0;
  }
  Vec3d vec3(const Json& v, const Where& at, const Quantity& q) const {
    if (!v.is_array() || v.size() != 3)
      at.fail("must be an array of 3 numbers, got " +
              (v.is_array() ? "an array of " + std::to_string(v.size()) : type_name(v)));
    return Vec3d(number(v[0], at / 0, q), number(v[1], at / 1, q), number(v[2], at / 2, q));
  }
  /// A 3×3 matrix as three rows, or a diagonal as 3 numbers when `diagonal_ok`.
  Mat3d mat3(const Json& v, const Where& at, const Quantity& q, bool diagonal_ok) const {
    if (v.is_array() && v.size() == 3 && !v[0].is_array()) {
      if (!diagonal_ok) at.fail("must be 3 rows of 3 numbers");
      return vec3(v, at, q).asDiagonal();
    }
    if (!v.is_array() || v.size() != 3)
      at.fail(std::string("must be 3 rows of 3 numbers") + (diagonal_ok ? " or a diagonal" : "") +
              ", got " + (v.is_array() ? "an array of " + std::to_string(v.size()) : type_name(v)));
    Mat3d m;
    for (std::size_t i = 0; i < 3; ++i) m.row(i) = vec3(v[i], at / i, q).transpose();
    return m;
  }
  /// An orientation: T (world -> frame) as 3 rows, or {"axis": [...], "angle": φ} for a frame
  /// turned by φ [rad] about the world axis.
  Mat3d orientation(const Json& v, const Where& at) const {
    if (v.is_object()) {
      check_keys(v, at, "an orientation", {"axis", "angle"}, {"axis", "angle"});
      const Vec3d axis = vec3(v["axis"], at / "axis", kDirection);
      if (!(axis.norm() > 1e-12)) (at / "axis").bad_value("must not be zero");
      return axis_rotation(axis.normalized(), number(v["angle"], at / "angle", kAngle));
    }
    return mat3(v, at, kRotation, false);
  }
  TimeFunction time_function(const Json& v, const Where& at, const Signal& s) const {
    if (!v.is_object()) return TimeFunction::constant(number(v, at, s.value));
    if (v.size() != 1)
      at.fail(
          "a time function is one of {\"constant\": c}, {\"step\": {...}}, {\"ramp\": {...}}, "
          "{\"sine\": {...}}, {\"spin_up\": {...}}");
    const std::string kind = v.begin().key();
    const Json& a = v.begin().value();
    const Where w = at / kind;
    auto get = [&](const char* key, double fallback, const Quantity& q) {
      return a.contains(key) ? number(a[key], w / key, q) : fallback;
    };
    if (kind == "constant") return TimeFunction::constant(number(a, w, s.value));
    if (kind == "step") {
      check_keys(a, w, "a step", {"height", "t0", "offset"}, {"height"});
      return TimeFunction::step(get("height", 0, s.value), get("t0", 0, kTime),
                                get("offset", 0, s.value));
    }
    if (kind == "ramp") {
      check_keys(a, w, "a ramp", {"height", "duration", "t0", "offset"}, {"height", "duration"});
      return TimeFunction::ramp(get("height", 0, s.value), get("duration", 1, kDuration),
                                get("t0", 0, kTime), get("offset", 0, s.value));
    }
    if (kind == "sine") {
      check_keys(a, w, "a sine", {"amplitude", "freq", "phase", "offset", "t0"},
                 {"amplitude", "freq"});
      return TimeFunction::sine(get("amplitude", 0, s.value), get("freq", 1, kFrequency),
                                get("phase", 0, kAngle), get("offset", 0, s.value),
                                get("t0", 0, kTime));
    }
    if (kind == "spin_up") {
      check_keys(a, w, "a spin-up", {"rate", "duration"}, {"rate", "duration"});
      return TimeFunction::spin_up(get("rate", 0, s.rate), get("duration", 1, kDuration));
    }
    w.fail("unknown time function " + quote_text(kind) +
           "; one of constant, step, ramp, sine, spin_up");
  }
  LoadFunctions load(const Json& v, const Where& at, const Signal& s) const {
    if (!v.is_array() || v.size() != 3)
      at.fail("must be an array of 3 time functions (numbers, expressions or objects), got " +
              (v.is_array() ? "an array of " + std::to_string(v.size()) : type_name(v)));
    return {time_function(v[0], at / 0, s), time_function(v[1], at / 1, s),
            time_function(v[2], at / 2, s)};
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
  void number(const char* key, double& out, const Quantity& q) const {
    if (has(key)) out = r.number(obj[key], at / key, q);
  }
  void count(const char* key, int& out) const {
    if (has(key)) out = r.count(obj[key], at / key);
  }
  void flag(const char* key, bool& out) const {
    if (has(key)) out = r.flag(obj[key], at / key);
  }
  void vec3(const char* key, Vec3d& out, const Quantity& q) const {
    if (has(key)) out = r.vec3(obj[key], at / key, q);
  }
};

/// The units of a joint's coordinate: a Revolute's angle or a Prismatic's position.
struct AxisQuantities {
  const Quantity &coordinate, &rate, &spring, &damper;
  const Signal &drive, &motion;
  const char* coordinate_name;
};
const Signal kAngleSignal{kAngle, kSpin};
const Signal kPositionSignal{kPosition, kSpeed};
const AxisQuantities kHinge{kAngle,        kSpin,        kAngularSpring, kAngularDamper,
                            kTorqueSignal, kAngleSignal, "angle"};
const AxisQuantities kSlider{kPosition,    kSpeed,          kLinearSpring, kLinearDamper,
                             kForceSignal, kPositionSignal, "position"};

void read_axis(const Params& p, AxisParams& axis, const AxisQuantities& q) {
  if (p.has("motion")) {
    // a prescribed coordinate leaves the joint no freedom: its start, its rate and any force law
    // would be ignored, so they are refused rather than silently dropped
    for (const char* key : {"start", "rate_start", "c", "rest", "d", "drive"})
      if (p.has(key))
        (p / key).fail(std::string("has no effect with a prescribed motion: the motion sets the ") +
                       q.coordinate_name +
                       " at every time, t = 0 included, and the axis force is " +
                       "whatever it takes; give " + key + " or motion, not both");
    axis.motion = p.r.time_function(p["motion"], p / "motion", q.motion);
    return;
  }
  p.number("start", axis.start, q.coordinate);
  p.number("rate_start", axis.rate_start, q.rate);
  p.number("c", axis.c, q.spring);
  p.number("rest", axis.rest, q.coordinate);
  p.number("d", axis.d, q.damper);
  if (p.has("drive")) axis.drive = p.r.time_function(p["drive"], p / "drive", q.drive);
}

void read_mass(const Params& p, MassProperties& mass) {
  p.number("m", mass.m, kMass);
  p.vec3("r_CM", mass.r_CM, kPosition);
  if (p.has("I")) mass.I = p.r.mat3(p["I"], p / "I", kInertia, true);
}

void read_start(const Params& p, RootStart& start) {
  if (!p.has("start")) return;
  const Json& s = p["start"];
  const Where at = p / "start";
  check_keys(s, at, "a start state", {"r_0", "T", "v_0", "w_a"});
  const Params q{s, at, p.r};
  q.vec3("r_0", start.r_0, kPosition);
  if (q.has("T")) start.T = p.r.orientation(s["T"], at / "T");
  q.vec3("v_0", start.v_0, kSpeed);
  q.vec3("w_a", start.w_a, kSpin);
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
  auto dims = [&](const std::vector<std::string>& keys, const std::vector<const Quantity*>& q) {
    check_keys(a, w, "a " + kind + " section", keys, keys);
    std::vector<double> v;
    for (std::size_t k = 0; k < keys.size(); ++k)
      v.push_back(p.r.number(a[keys[k]], w / keys[k], *q[k]));
    return v;
  };
  const Quantity* size = &kSectionSize;
  if (kind == "rectangle") {
    const auto v = dims({"h", "w"}, {size, size});
    return CrossSection::rectangle(v[0], v[1]);
  }
  if (kind == "circle") return CrossSection::circle(dims({"d"}, {size})[0]);
  if (kind == "square_pipe") {
    const auto v = dims({"w_o", "t"}, {size, size});
    return CrossSection::square_pipe(v[0], v[1]);
  }
  if (kind == "tube") {
    const auto v = dims({"d_o", "t"}, {size, size});
    return CrossSection::tube(v[0], v[1]);
  }
  if (kind == "general") {
    const auto v =
        dims({"A", "I_y", "I_z", "K_v"}, {&kArea, &kAreaMoment, &kAreaMoment, &kAreaMoment});
    return CrossSection::general(v[0], v[1], v[2], v[3]);
  }
  w.fail("unknown section " + quote_text(kind) +
         "; one of rectangle, circle, square_pipe, tube, general");
}

void read_beam_spec(const Params& p, BeamSpec& b) {
  p.number("L", b.L, kBeamLength);
  p.count("nelm", b.nelm);
  p.number("E", b.E, kModulus);
  p.number("G", b.G, kModulus);
  p.number("rho", b.rho, kDensity);
  if (p.has("section")) b.section = read_section(p);
}

/// modes ("auto", -1 or a whole number), f_max and mode_tol of a modal body (DynBeam, FeBody).
void read_modes(const Params& p, int& modes, double& f_max, double& mode_tol) {
  if (p.has("modes")) {
    const Json& v = p["modes"];
    // "auto", or a value: -1 (a parameter's word auto) or a whole number of modes, at most the
    // named models' 6000 (modal_param_specs)
    const Quantity any{ParamRange::between(-1e300, 1e300), "1"};
    const double m = v.is_string() && v.get<std::string>() == "auto"
                         ? DynBeam::kAutoModes
                         : p.r.number(v, p / "modes", any);
    if (!(m == DynBeam::kAutoModes || (m >= 0 && m <= 6000 && m == std::floor(m))))
      (p / "modes")
          .bad_value("must be a whole number from 0 to 6000, or auto (-1), got " + exact_text(m));
    modes = static_cast<int>(m);
  }
  const double default_tol = mode_tol;
  p.number("f_max", f_max, kMaxFrequency);
  p.number("mode_tol", mode_tol, kModeTol);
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
    q.number("alpha1", r.alpha1, kAlpha1);
    q.number("alpha2", r.alpha2, kAlpha2);
    return r;
  }
  if (d.contains("alpha1") || d.contains("alpha2"))
    at.fail("give either zeta (with f1, f2 or material) or alpha1 and alpha2, not both");
  const double zeta = p.r.number(d["zeta"], at / "zeta", kZeta);
  if (!d.contains("f1")) at.fail("a damping ratio zeta needs the frequency f1 [Hz]");
  const double f1 = p.r.number(d["f1"], at / "f1", kModeFrequency);
  bool material = false;
  q.flag("material", material);
  if (material) return RayleighDamping::material(zeta, f1);
  if (!d.contains("f2")) at.fail("Rayleigh damping by ratio needs f2 [Hz] (or material: true)");
  const double f2 = p.r.number(d["f2"], at / "f2", kModeFrequency);
  if (!(f2 > f1))
    (at / "f2").bad_value("must be greater than f1 = " + exact_text(f1) + " Hz, got " +
                          exact_text(f2));
  return RayleighDamping::from_ratio(zeta, f1, f2);
}

Eigen::VectorXd read_vector(const Params& p, const char* key, const Quantity& q) {
  const Json& v = p[key];
  if (!v.is_array()) (p / key).fail("must be an array of numbers, got " + type_name(v));
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    out(static_cast<Eigen::Index>(i)) = p.r.number(v[i], p / key / i, q);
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
          p.vec3("g", w.g, kGravity);
          return m.add<World>(n, w);
        }}},
      {"Fixed",
       {{"r", "T"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Fixed::Params f;
          p.vec3("r", f.r, kPosition);
          if (p.has("T")) f.T = p.r.orientation(p["T"], p / "T");
          return m.add<Fixed>(n, f);
        }}},
      {"FixedTranslation",
       {{"r_AB"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FixedTranslation::Params f;
          p.vec3("r_AB", f.r_AB, kPosition);
          return m.add<FixedTranslation>(n, f);
        }}},
      {"FixedRotation",
       {{"r", "n", "angle"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FixedRotation::Params f;
          p.vec3("r", f.r, kPosition);
          p.vec3("n", f.n, kDirection);
          p.number("angle", f.angle, kAngle);
          return m.add<FixedRotation>(n, f);
        }}},
      {"Revolute",
       {{"n", "start", "rate_start", "c", "rest", "d", "drive", "motion"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Revolute::Params j;
          p.vec3("n", j.n, kDirection);
          read_axis(p, j.axis, kHinge);
          return m.add<Revolute>(n, j);
        }}},
      {"Prismatic",
       {{"n", "start", "rate_start", "c", "rest", "d", "drive", "motion"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          Prismatic::Params j;
          p.vec3("n", j.n, kDirection);
          read_axis(p, j.axis, kSlider);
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
          p.vec3("r_AB", b.r_AB, kPosition);
          read_mass(p, b.mass);
          read_start(p, b.start);
          return m.add<BodyShape>(n, b);
        }}},
      {"WorldForce",
       {{"force"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          WorldForce::Params f;
          if (p.has("force")) f.value = p.r.load(p["force"], p / "force", kForceSignal);
          return m.add<WorldForce>(n, f);
        }}},
      {"FrameForce",
       {{"force"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FrameForce::Params f;
          if (p.has("force")) f.value = p.r.load(p["force"], p / "force", kForceSignal);
          return m.add<FrameForce>(n, f);
        }}},
      {"WorldTorque",
       {{"torque"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          WorldTorque::Params f;
          if (p.has("torque")) f.value = p.r.load(p["torque"], p / "torque", kTorqueSignal);
          return m.add<WorldTorque>(n, f);
        }}},
      {"FrameTorque",
       {{"torque"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          FrameTorque::Params f;
          if (p.has("torque")) f.value = p.r.load(p["torque"], p / "torque", kTorqueSignal);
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
          if (p.has("q_start")) b.q_start = read_vector(p, "q_start", kElasticCoordinate);
          if (p.has("qd_start")) b.qd_start = read_vector(p, "qd_start", kElasticRate);
          read_start(p, b.start);
          return m.add<DynBeam>(n, b);
        }}},
      {"FeBody",
       {{"folder", "damping", "modes", "f_max", "mode_tol", "start"},
        [](Model& m, const std::string& n, const Params& p) -> Component& {
          if (!p.has("folder") || !p["folder"].is_string() ||
              p["folder"].get_ref<const std::string&>().empty())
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
          p.number("alpha2", b.alpha2, kAlpha2);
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
  // shown by `params` only: kept printable there (escaped, cut to 400 bytes)
  auto text = [&](const char* key) {
    if (!v.contains(key)) return std::string();
    if (!v[key].is_string()) (at / key).fail("must be a string, got " + type_name(v[key]));
    return printable(v[key].get_ref<const std::string&>());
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
        (at / "words" / word)
            .fail("a word must be " + kIdentifierRule + ", got " + quote_text(word));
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
  // the fixed-step settings would be ignored by another method: refused, not dropped
  if (v.contains("dt") && o.method == Method::ida)
    (at / "dt").fail(
        "applies to the fixed-step methods only: give \"method\": \"genalpha\" or "
        "\"rk4\", or leave dt out");
  if (v.contains("rho_inf") && o.method != Method::genalpha)
    (at / "rho_inf")
        .fail("applies to \"method\": \"genalpha\" only; leave it out or choose genalpha");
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
    at.fail("no component " + quote_text(comp) + "; the components are " + joined_keys(names));
  }
  const Component& component = *m.components()[c->second];
  std::vector<std::string> frames;
  for (const Frame* f : component.frames()) {
    if (dot != std::string::npos && f->name() == s.substr(dot + 1)) return *f;
    frames.push_back(comp + "." + f->name());
  }
  at.fail(quote_text(s) + " is not a frame of " + comp + " (" + component.type() +
          "); its frames are " + joined_keys(frames));
}

/// The components' names and types, checked when the file is read (so that `params` and every
/// command refuse a scene that no build could make): each a known type and a new identifier.
void check_components(const Json& components, const Where& root) {
  const Where at = root / "components";
  if (!components.is_array() || components.empty())
    at.fail("must be a non-empty array of components");
  std::map<std::string, std::size_t> seen;
  for (std::size_t k = 0; k < components.size(); ++k) {
    const Json& c = components[k];
    const Where w = at / k;
    check_keys(c, w, "a component", {"name", "type", "params"}, {"name", "type"});
    if (!c["name"].is_string()) (w / "name").fail("must be a string, got " + type_name(c["name"]));
    if (!c["type"].is_string()) (w / "type").fail("must be a string, got " + type_name(c["type"]));
    const std::string& name = c["name"].get_ref<const std::string&>();
    const std::string& type = c["type"].get_ref<const std::string&>();
    if (!kinds().count(type))
      (w / "type")
          .fail("unknown component type " + quote_text(type) + "; the types are " +
                joined_keys(kind_names()));
    if (!identifier(name))
      (w / "name")
          .fail("must be " + kIdentifierRule + ": it begins the component's output names, got " +
                quote_text(name));
    const auto [first, added] = seen.emplace(name, k);
    if (!added)
      (w / "name")
          .fail("a second component named '" + name + "' (the first is /components/" +
                std::to_string(first->second) + ")");
    if (c.contains("params") && !c["params"].is_object())
      (w / "params")
          .fail("must be an object of the component's parameters, got " + type_name(c["params"]));
  }
}

void build_scene(const Json& scene, const std::string& file, Model& m, const ParamValues& values,
                 const std::vector<std::string>& names) {
  const Reader reader(values, names);
  const Where root{&file, ""};
  std::map<std::string, std::size_t> index;  // component name -> position in the Model
  const Json& components = scene["components"];
  for (std::size_t k = 0; k < components.size(); ++k) {  // checked by check_components
    const Json& c = components[k];
    const Where at = root / "components" / k;
    const std::string name = c["name"].get<std::string>(), type = c["type"].get<std::string>();
    const Kind& kind = kinds().at(type);
    static const Json empty = Json::object();
    const Json& params = c.contains("params") ? c["params"] : empty;
    const Where pat = at / "params";
    check_keys(params, pat, type + "'s parameters", kind.keys);
    try {
      kind.make(m, name, Params{params, pat, reader});
    } catch (const ParameterError& e) {
      if (pat.located(e.what())) throw;
      pat.bad_value(e.what());  // the component's own check, from its constructor
    } catch (const ModelError& e) {
      if (at.located(e.what())) throw;
      at.fail(e.what());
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
        (at / k).fail(
            "must be a pair [\"a.frame\", \"b.frame\"], got " +
            (pair.is_array() ? "an array of " + std::to_string(pair.size()) : type_name(pair)));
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

/// The largest scene file read [bytes]. A scene is written by hand or generated with a few
/// lines per component: a thousand components take well under 1 MiB, the longest q_start
/// (6 values per element) some 100 kB. 16 MiB leaves room for those and bounds what reading
/// costs: the parsed document takes about ten times its text in memory.
constexpr long long kMaxSceneBytes = 16LL << 20;

/// The deepest JSON nesting read. A scene nests at most 7 deep (the scene, components, a
/// component, params, force, a sine, its values). nlohmann parses without recursion, but an
/// ordered_json object that grows while it is parsed copies its members, and a copy recurses:
/// 100000 nested arrays overflow a 128 KiB stack. 64 levels copy in a few KiB.
constexpr std::size_t kMaxJsonDepth = 64;

/// The most keys of one JSON object. An ordered_json object finds a key by a linear search, so
/// n keys cost n²/2 comparisons to parse: 200000 keys took a minute. A scene's largest object
/// is its parameters, a few dozen; at 1000 keys a 16 MiB file of them parses in seconds.
constexpr std::size_t kMaxObjectKeys = 1000;

[[noreturn]] void cannot_read(const std::string& path, const std::string& why) {
  throw ModelError(printable(path, kMessageBytes) + ": cannot read the scene file: " + why);
}

/// The file's text. Opened without blocking and checked to be a regular file before it is read,
/// so that a FIFO, a device or a directory is refused at once (a symlink is followed).
std::string read_scene_text(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) cannot_read(path, errno == ENOENT ? "no such file" : std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) cannot_read(path, std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    cannot_read(path, std::string("not a regular file (") +
                          (S_ISDIR(st.st_mode)    ? "a directory"
                           : S_ISFIFO(st.st_mode) ? "a FIFO"
                           : S_ISSOCK(st.st_mode) ? "a socket"
                                                  : "a device") +
                          "); a scene is a JSON file");
  const std::string too_large = "larger than 16 MiB (" + std::to_string(kMaxSceneBytes) +
                                " bytes), the most a scene file may be";
  if (st.st_size > kMaxSceneBytes) cannot_read(path, too_large);
  std::string text;
  char buf[65536];
  for (;;) {  // to the end, which a growing file may put beyond st_size
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) cannot_read(path, std::strerror(errno));
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (static_cast<long long>(text.size()) > kMaxSceneBytes) cannot_read(path, too_large);
  }
  return text;
}

/// The document, refusing what JSON parsers accept silently, a key given twice in one object
/// (nlohmann would keep the last value), and what would cost more than its worth to read:
/// nesting deeper than kMaxJsonDepth, objects of more than kMaxObjectKeys keys.
Json parse_scene(const std::string& text, const std::string& path) {
  // where the parser is: one level per open object or array, with its current key or index
  struct Level {
    bool object;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;
  };
  std::vector<Level> levels;
  auto where = [&](std::size_t depth) {  // the path of the value at levels[depth - 1]'s cursor
    Where w{&path, ""};
    for (std::size_t k = 0; k < depth; ++k)
      w = levels[k].object ? w / levels[k].key : w / levels[k].index;
    return w;
  };
  const Json::parser_callback_t check = [&](int, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        if (levels.size() >= kMaxJsonDepth)
          where(levels.size())
              .fail("nested more than " + std::to_string(kMaxJsonDepth) +
                    " deep; a scene nests at most 7 deep");
        levels.push_back({event == Json::parse_event_t::object_start, {}, {}, 0});
        break;
      case Json::parse_event_t::key: {
        Level& l = levels.back();
        l.key = parsed.get<std::string>();
        if (l.keys.size() >= kMaxObjectKeys)
          where(levels.size() - 1)
              .fail("an object of more than " + std::to_string(kMaxObjectKeys) +
                    " keys; a scene's largest (its parameters) has a few dozen");
        if (!l.keys.insert(l.key).second)
          where(levels.size() - 1)
              .fail("the key " + quote_text(l.key) +
                    " is given twice in this object; JSON keeps one of the two values, so say "
                    "which: remove the other");
        break;
      }
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        levels.pop_back();
        if (!levels.empty() && !levels.back().object) ++levels.back().index;
        break;
      case Json::parse_event_t::value:
        if (!levels.empty() && !levels.back().object) ++levels.back().index;
        break;
    }
    return true;
  };
  try {
    return Json::parse(text, check);
  } catch (const Json::exception& e) {  // a syntax error, a number out of range, bad UTF-8
    std::string what = e.what();
    const std::size_t tag = what.find("] ");  // "[json.exception.parse_error.101] parse ..."
    if (what.rfind("[json.exception", 0) == 0 && tag != std::string::npos)
      what = what.substr(tag + 2);
    throw ModelError(printable(path, kMessageBytes) + ": not valid JSON: " + printable(what));
  }
}

}  // namespace

ModelSpec load_scene(const std::string& path) {
  auto scene = std::make_shared<Json>(parse_scene(read_scene_text(path), path));
  const Where root{&path, ""};
  check_keys(*scene, root, "a scene",
             {"flexframe_scene", "name", "description", "parameters", "components", "connections",
              "outputs", "solver"},
             {"flexframe_scene", "components"});
  if (!((*scene)["flexframe_scene"].is_number_integer() && (*scene)["flexframe_scene"] == 1))
    (root / "flexframe_scene")
        .fail("must be 1 (the format's version), got " + type_name((*scene)["flexframe_scene"]));
  ModelSpec spec;
  if (scene->contains("name")) {
    const Json& name = (*scene)["name"];
    if (!name.is_string()) (root / "name").fail("must be a string, got " + type_name(name));
    spec.name = name.get<std::string>();
    if (!identifier(spec.name))
      (root / "name")
          .fail("must be " + kIdentifierRule + ": it names the default result file, got " +
                quote_text(spec.name));
  } else {  // the file's name without .json, if it can be shown as it is
    spec.name = std::filesystem::path(path).stem().string();
    if (spec.name.empty() || spec.name.size() > kMaxNameBytes || printable(spec.name) != spec.name)
      root.fail("needs a \"name\" (" + kIdentifierRule + "): the file's name " +
                quote_text(spec.name) + " cannot name the model and its default result file");
  }
  if (scene->contains("description")) {
    const Json& d = (*scene)["description"];
    if (!d.is_string()) (root / "description").fail("must be a string, got " + type_name(d));
    spec.description = printable(d.get_ref<const std::string&>());  // shown by params, list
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
            .fail(quote_text(name) + " cannot be a parameter's name: it must be " +
                  kIdentifierRule + ", other than pi and the functions");
      spec.params.push_back(read_param(name, v, root / "parameters" / name));
      names.push_back(name);
    }
  }
  check_components((*scene)["components"], root);
  if (scene->contains("outputs")) {
    const Json& outputs = (*scene)["outputs"];
    if (!outputs.is_array()) (root / "outputs").fail("must be an array of name patterns");
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      const Json& o = outputs[k];
      if (!o.is_string()) (root / "outputs" / k).fail("must be a string, got " + type_name(o));
      const std::string& pattern = o.get_ref<const std::string&>();
      // a pattern reaches messages ("matches no variable") as it is: printable text only
      if (pattern.empty() || pattern.size() > kMaxNameBytes || printable(pattern) != pattern)
        (root / "outputs" / k)
            .fail("must be a name pattern of 1 to 200 bytes without control characters, got " +
                  quote_text(pattern));
      spec.outputs.push_back(pattern);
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
