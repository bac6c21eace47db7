// flexframe/core/errors.hpp — one exception type per kind of failure.
//
// Messages are shaped `<component>.<connector>.<variable>: what is wrong (value); hint`.
#pragma once

#include <stdexcept>
#include <string>

namespace flexframe {

/// The model is ill-formed: unconnected frames, unbalanced or singular equations, loops, names.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter value is out of range or unknown.
class ParameterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The integrator or the static solver failed.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run was asked to stop (SolverOptions::stop_request, set by a signal handler).
class Interrupted : public SolverError {
 public:
  using SolverError::SolverError;
};

/// A result file could not be written: the message names the path and the system's reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace flexframe
