// models/scene.hpp — scene files: a model written as JSON instead of C++ (docs/scene-format.md).
//
// A scene names its parameters (with defaults, units, ranges), its components (type, name,
// parameters: numbers or expressions of the scene's parameters), its connections, the outputs it
// records by default and its solver settings. load_scene() turns it into a ModelSpec, so that
// `flexframe run scene.json`, `structure`, `static`, `params` and `--set` treat it as they treat
// a named model. Every error names the file and the JSON path of what is wrong and says what is
// expected: "beam.json:/components/2/params/L: must be a finite number from 1e-06 to 1000 [m],
// got -1". Every numeric value has the physical range of its quantity, as the named models
// declare them; text from the file reaches messages escaped (printable()).
#pragma once

#include <string>

#include "models/registry.hpp"

namespace flexframe {

/// Reads and checks the scene file at `path`: a regular file (symlinks followed) of at most
/// 16 MiB, JSON without duplicate keys, nested at most 64 deep, at most 1000 keys an object; its
/// names, component types and output patterns. The returned spec's build() constructs the
/// components from the parameter values it is given (defaults, or those of --set), checking
/// each value against its range (docs/scene-format.md, "Ranges").
/// @throws ModelError for a file that cannot be read, is not a regular file, is too large or is
///   not valid JSON, or a structure that is not a scene; ParameterError for a parameter
///   declaration that is out of its own range. build() throws ParameterError for a value out of
///   its range, ModelError for a malformed one.
ModelSpec load_scene(const std::string& path);

/// A registered model by name, or a scene by path (a name ending in `.json`), loaded once.
/// @throws ModelError as find_model() and load_scene() do.
const ModelSpec& find_model_or_scene(const std::string& name);

/// Evaluates an expression of numbers, named values, + − * / ^, parentheses and the functions
/// sin cos tan sqrt abs exp log (and the constant pi). `lookup` gives a name's value or returns
/// false. At most 10000 characters, nested at most 64 deep.
/// @throws std::invalid_argument saying what is wrong, at which character (the expression shown
///   printable).
double evaluate_expression(const std::string& text,
                           const std::function<bool(const std::string&, double&)>& lookup);

}  // namespace flexframe
