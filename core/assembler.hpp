// core/assembler.hpp — Model -> Dae, in stages:
//   topology   connection sets become nodes; every frame must be connected;
//   forest     components' kinematic links form a spanning forest of the nodes: each tree has
//              exactly one source (World, Fixed) or, lacking one, one enabled root body;
//              an edge that would close a loop is refused (loop cuts are a later stage);
//   declare    each component declares its variables and equations for its role;
//   index      global variables (24 potentials per node, 6 flows per frame, internals) and
//              equations (component blocks, then 6 connection sums per node);
//   pattern    incidence from the structural scalar Dep; balance, singularity and index checks
//              (core/graph.hpp); the CSC pattern and per-component scatter positions.
#pragma once

#include <string>

#include "core/dae.hpp"
#include "core/model.hpp"

namespace flexframe {

/// Assembles the model into a DAE. The model must outlive the returned Dae.
/// @throws ModelError for unconnected frames, closed loops, trees without a source or free body,
///   and structurally singular or higher-index systems (naming components and variables).
/// @throws ParameterError for invalid component parameters.
Dae assemble(Model& model, const std::string& model_name = "model");

class Assembler {
 public:
  static Dae run(Model& model, const std::string& model_name);

 private:
  static void colour_columns(Dae::Slot& slot);
  /// Moves the entries of the component's dense rows (Component::dense_equations) from
  /// slot.jac to slot.dense_jac, before the colouring.
  static void split_dense_rows(Dae::Slot& slot);
};

}  // namespace flexframe
