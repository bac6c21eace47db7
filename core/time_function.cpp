#include "flexframe/core/time_function.hpp"

#include <cmath>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;

/// Every number that defines a time function must be finite.
void require_finite(const char* function,
                    std::initializer_list<std::pair<const char*, double>> args) {
  for (const auto& [name, v] : args)
    if (!std::isfinite(v))
      throw ParameterError(std::string(function) + "." + name + ": must be finite (" +
                           exact_text(v) + ")");
}
}  // namespace

TimeFunction TimeFunction::constant(double c) {
  require_finite("constant", {{"value", c}});
  TimeFunction f;
  f.offset_ = c;
  return f;
}

TimeFunction TimeFunction::step(double height, double t0, double offset) {
  require_finite("step", {{"height", height}, {"t0", t0}, {"offset", offset}});
  TimeFunction f;
  f.kind_ = Kind::kStep;
  f.a_ = height;
  f.t0_ = t0;
  f.offset_ = offset;
  return f;
}

TimeFunction TimeFunction::ramp(double height, double duration, double t0, double offset) {
  require_finite("ramp",
                 {{"height", height}, {"duration", duration}, {"t0", t0}, {"offset", offset}});
  if (!(duration > 0.0))
    throw ParameterError("ramp.duration: must be positive (" + exact_text(duration) + ")");
  TimeFunction f;
  f.kind_ = Kind::kRamp;
  f.a_ = height;
  f.b_ = duration;
  f.t0_ = t0;
  f.offset_ = offset;
  return f;
}

TimeFunction TimeFunction::sine(double amplitude, double freq, double phase, double offset,
                                double t0) {
  require_finite(
      "sine",
      {{"amplitude", amplitude}, {"freq", freq}, {"phase", phase}, {"offset", offset}, {"t0", t0}});
  TimeFunction f;
  f.kind_ = Kind::kSine;
  f.a_ = amplitude;
  f.b_ = freq;
  f.c_ = phase;
  f.offset_ = offset;
  f.t0_ = t0;
  return f;
}

TimeFunction TimeFunction::spin_up(double rate, double duration) {
  require_finite("spin_up", {{"rate", rate}, {"duration", duration}});
  if (!(duration > 0.0))
    throw ParameterError("spin_up.duration: must be positive (" + exact_text(duration) + ")");
  TimeFunction f;
  f.kind_ = Kind::kSpinUp;
  f.a_ = rate;
  f.b_ = duration;
  return f;
}

double TimeFunction::value(double t) const {
  switch (kind_) {
    case Kind::kConstant:
      return offset_;
    case Kind::kStep:
      return t < t0_ ? offset_ : offset_ + a_;
    case Kind::kRamp:
      if (t < t0_) return offset_;
      if (t > t0_ + b_) return offset_ + a_;
      return offset_ + a_ * (t - t0_) / b_;
    case Kind::kSine:
      if (t < t0_) return offset_;
      return offset_ + a_ * std::sin(kTwoPi * b_ * (t - t0_) + c_);
    case Kind::kSpinUp: {
      if (t < 0.0) return 0.0;
      if (t > b_) return a_ * (t - 0.5 * b_);  // Ω·t − Ω·T/2
      const double c = b_ / kTwoPi;            // (Ω/T)·(t²/2 + (T/2π)²·(cos(2πt/T) − 1))
      return a_ / b_ * (0.5 * t * t + c * c * (std::cos(t / c) - 1.0));
    }
  }
  return 0.0;
}

double TimeFunction::first(double t) const {
  switch (kind_) {
    case Kind::kConstant:
    case Kind::kStep:
      return 0.0;
    case Kind::kRamp:
      return (t < t0_ || t > t0_ + b_) ? 0.0 : a_ / b_;
    case Kind::kSine:
      if (t < t0_) return 0.0;
      return a_ * kTwoPi * b_ * std::cos(kTwoPi * b_ * (t - t0_) + c_);
    case Kind::kSpinUp: {
      if (t < 0.0) return 0.0;
      if (t > b_) return a_;
      const double c = b_ / kTwoPi;  // (Ω/T)·(t − (T/2π)·sin(2πt/T))
      return a_ / b_ * (t - c * std::sin(t / c));
    }
  }
  return 0.0;
}

double TimeFunction::second(double t) const {
  if (kind_ == Kind::kSpinUp) {
    if (t < 0.0 || t > b_) return 0.0;
    return a_ / b_ * (1.0 - std::cos(kTwoPi * t / b_));  // (Ω/T)·(1 − cos(2πt/T))
  }
  if (kind_ != Kind::kSine || t < t0_) return 0.0;
  const double w = kTwoPi * b_;
  return -a_ * w * w * std::sin(w * (t - t0_) + c_);
}

void TimeFunction::breakpoints(std::vector<double>& out) const {
  switch (kind_) {
    case Kind::kConstant:
      return;
    case Kind::kStep:
    case Kind::kSine:
      out.push_back(t0_);
      return;
    case Kind::kRamp:
      out.push_back(t0_);
      out.push_back(t0_ + b_);
      return;
    case Kind::kSpinUp:
      out.push_back(b_);
      return;
  }
}

std::string TimeFunction::describe() const {
  std::ostringstream s;
  switch (kind_) {
    case Kind::kConstant:
      s << "constant(" << offset_ << ")";
      break;
    case Kind::kStep:
      s << "step(height=" << a_ << ", t0=" << t0_ << " s, offset=" << offset_ << ")";
      break;
    case Kind::kRamp:
      s << "ramp(height=" << a_ << ", duration=" << b_ << " s, t0=" << t0_
        << " s, offset=" << offset_ << ")";
      break;
    case Kind::kSine:
      s << "sine(amplitude=" << a_ << ", freq=" << b_ << " Hz, phase=" << c_
        << " rad, offset=" << offset_ << ", t0=" << t0_ << " s)";
      break;
    case Kind::kSpinUp:
      s << "spin_up(rate=" << a_ << " rad/s, duration=" << b_ << " s)";
      break;
  }
  return s.str();
}

}  // namespace flexframe
