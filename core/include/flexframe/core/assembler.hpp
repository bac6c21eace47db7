// flexframe/core/assembler.hpp — Model -> Dae, in stages (Assembler::run calls them in this order):
//   topology         connection sets become nodes; every frame must be connected; gravity;
//   spanning_forest  components' kinematic links form a spanning forest of the nodes and of
//                    the ground (every source's other end): a tree without a source gets one
//                    enabled root body; a link that would close a loop is the loop's cut (joints
//                    are cut first, then rigid connections, then bodies; sources never);
//   declare          each component declares its variables and equations for its role; where a
//                    massless body meets loads only, they also declare the rates of their cut
//                    flows there (the node then sums those too);
//   close_loops      (core/loop_closure.cpp) each cut frame moves to a node of its own, joined
//                    to its old node by a LoopCut; the position kinematics are solved, the
//                    redundant constraints dropped, and as many loop coordinates chosen as
//                    dependent (algebraic, with dummy derivatives), closed at the start;
//   index            global variables (24 potentials per node, 6 flows per frame, internals) and
//                    equations (component blocks, then 6 connection sums per node);
//   pattern          incidence from the structural scalar Dep; misused derivatives, empty rows;
//   check_structure  balance, singularity and index (flexframe/core/graph.hpp), the BLT blocks;
//   classify         what each unknown is for the solver: derivative level or not;
//   reduce           removes what needs no solving: the unknowns a time-invariant component
//                    fixes alone (a source's potentials: constants, solved once here), the flows
//                    of one-frame nodes (zero) and of two-frame nodes (f_b = −f_a, aliases), with
//                    the equations that gave them, and the explicit assignments of size-1 BLT
//                    blocks (computed before every evaluation); the solvers work on the rest, and
//                    Dae::expand() gives the full vector back for outputs;
//   scatter          the CSC pattern, per-component scatter positions, dense rows, colouring, and
//                    the elimination of the assigned unknowns from the Jacobian;
//   outputs          the recorded names (every frame's potentials and flows, every internal).
// Each stage reads the results of the earlier ones (Topology, the roots, the Dae's index,
// graph::Incidence, graph::IndexAnalysis) and fills its part of the Dae.
#pragma once

#include <set>
#include <string>

#include "flexframe/core/dae.hpp"
#include "flexframe/core/graph.hpp"
#include "flexframe/core/model.hpp"

namespace flexframe {

struct AssembleOptions {
  /// Run the reduce stage. Off, the solvers see every unknown and equation (for comparing the
  /// two, and for looking at the full system).
  bool reduce = true;
};

/// Assembles the model into a DAE. The Dae shares the ownership of the model's components
/// (Model::share_components), so it stays valid after the Model is gone.
/// @throws ModelError for unconnected frames, trees without a source or free body, loops that
///   cannot close, and structurally singular or higher-index systems (naming components and
///   variables).
/// @throws ParameterError for invalid component parameters.
Dae assemble(Model& model, const std::string& model_name = "model",
             const AssembleOptions& options = {});

class Assembler {
 public:
  static Dae run(Model& model, const std::string& model_name, const AssembleOptions& options);

 private:
  struct Topology;  // core/assembler_internal.hpp
  struct LoopPlan;

  static Topology topology(Model& model, StructureReport& report);
  /// The components that own a free tree's rigid-body states; the loop cuts go to t.cuts.
  static std::set<const Component*> spanning_forest(Topology& t, StructureReport& report);
  /// Cuts the loops (core/loop_closure.cpp): adds the LoopCuts to t and to dae.owned_.
  /// The nodes where a massless component (Component::massless) meets loads only: there its
  /// cut flows' rates are declared and summed (Topology::rate_node).
  static void mark_flow_rate_nodes(Topology& t, const std::set<const Component*>& roots);
  static LoopPlan close_loops(Topology& t, Dae& dae);
  static void index(const Topology& t, const LoopPlan& plan, Dae& dae);
  static graph::Incidence pattern(Dae& dae);
  static graph::IndexAnalysis check_structure(const graph::Incidence& incidence, Dae& dae);
  /// With loop cuts: the index of the system without their reduction, for the report.
  static void report_unreduced_index(const graph::Incidence& incidence, Dae& dae);
  static void classify(const graph::Incidence& incidence, const graph::IndexAnalysis& analysis,
                       Dae& dae);
  /// Returns the incidence of the extended system: the solver's equations and unknowns, then
  /// the assigning equations and the assigned unknowns (Dae::Slot).
  static graph::Incidence reduce(const graph::Incidence& incidence,
                                 const graph::IndexAnalysis& analysis, bool enabled, Dae& dae);
  /// The solver's CSC pattern (with the fill of the assigned unknowns' elimination), the
  /// extended one, every component's scatter positions, dense rows and colouring, and the
  /// elimination program.
  static void scatter(const graph::Incidence& extended, Dae& dae);
  static void outputs(const Model& model, Dae& dae);

  static void colour_columns(Dae::Slot& slot);
  /// Moves the entries of the component's dense rows (Component::dense_equations) from
  /// slot.jac to slot.dense_jac, before the colouring.
  static void split_dense_rows(Dae::Slot& slot);
};

}  // namespace flexframe
