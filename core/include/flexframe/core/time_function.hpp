// flexframe/core/time_function.hpp — scalar functions of time with exact first and second
// derivatives.
//
// Used for prescribed joint motion s(t), ṡ(t), s̈(t) and for driving forces and torques.
#pragma once

#include <string>
#include <vector>

namespace flexframe {

/// f(t) of one of a few standard shapes. Value semantics, no allocation when evaluated.
class TimeFunction {
 public:
  /// f = c
  static TimeFunction constant(double c);
  /// f = offset for t < t0, offset + height after (derivatives zero: a jump, for loads only)
  static TimeFunction step(double height, double t0 = 0.0, double offset = 0.0);
  /// linear from offset at t0 to offset + height at t0 + duration, constant outside [duration > 0]
  static TimeFunction ramp(double height, double duration, double t0 = 0.0, double offset = 0.0);
  /// f = offset + amplitude·sin(2π·freq·(t − t0) + phase) for t ≥ t0, offset before [freq in Hz]
  static TimeFunction sine(double amplitude, double freq, double phase = 0.0, double offset = 0.0,
                           double t0 = 0.0);
  /// The angle of a smooth spin-up to the rate `rate` [rad/s] over `duration` T [s] > 0 (Kane,
  /// Ryan and Banerjee 1987): f̈ = (Ω/T)·(1 − cos(2πt/T)) rises from 0 and returns to 0 at T, so
  ///   f = (Ω/T)·(t²/2 + (T/2π)²·(cos(2πt/T) − 1))  for 0 <= t <= T,
  ///   f = Ω·t − Ω·T/2                               for t > T,   and f = 0 for t < 0.
  /// f, ḟ and f̈ are continuous everywhere; T is a breakpoint (the third derivative has a kink).
  static TimeFunction spin_up(double rate, double duration);

  TimeFunction() = default;  // the zero function

  double value(double t) const;
  double first(double t) const;   ///< df/dt
  double second(double t) const;  ///< d²f/dt²
  /// A one-line description, e.g. "sine(amplitude=0.1, freq=10 Hz)".
  std::string describe() const;
  /// Appends the times where f, ḟ or f̈ jumps (step, ramp corners, sine start); the solver
  /// restarts there instead of stepping across.
  void breakpoints(std::vector<double>& out) const;
  /// Whether the value itself jumps (a step).
  bool jumps() const { return kind_ == Kind::kStep && a_ != 0.0; }

 private:
  enum class Kind { kConstant, kStep, kRamp, kSine, kSpinUp };
  Kind kind_ = Kind::kConstant;
  double a_ = 0.0, b_ = 0.0, c_ = 0.0, offset_ = 0.0, t0_ = 0.0;
};

}  // namespace flexframe
