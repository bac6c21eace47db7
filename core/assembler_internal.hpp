// core/assembler_internal.hpp — the stage results the assembler's stages pass on
// (core/assembler.cpp, core/loop_closure.cpp). Not part of the library's interface.
#pragma once

#include <array>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "flexframe/core/assembler.hpp"

namespace flexframe {

/// Where a closed loop is cut: the edge (or source) whose frame leaves its node.
struct LoopCutSite {
  Component* component = nullptr;
  const Frame* frame = nullptr;  ///< the frame that moves to a node of its own
  int tree_node = -1;            ///< the node the rest of the tree determines (LoopCut.frame_b)
  int cut_node = -1;             ///< the frame's own node once cut (LoopCut.frame_a)
  std::vector<const Component*> loop;  ///< the loop's members, the cut component last
};

/// Stage results passed on: the connection sets as nodes.
struct Assembler::Topology {
  std::vector<Component*> components;  ///< canonical order (by name, digits as numbers)
  std::vector<const Frame*> frames;    ///< every frame of every component, in that order
  std::unordered_map<const Frame*, int> frame_id;
  std::vector<int> node_of;                   ///< frame -> node
  std::vector<std::vector<int>> node_frames;  ///< node -> its frames
  Vec3d gravity = Vec3d::Zero();
  const Component* world = nullptr;
  std::vector<LoopCutSite> cuts;  ///< spanning_forest's, in the order found
  /// node -> whether its frames declare and sum flow rates (Assembler::mark_flow_rate_nodes)
  std::vector<bool> rate_node;
  int n_nodes() const { return static_cast<int>(node_frames.size()); }
  int node(const Frame* f) const { return node_of[frame_id.at(f)]; }
  /// Whether node n sums flow rates (a node made by a loop cut never does).
  bool rates_at(int n) const { return n < static_cast<int>(rate_node.size()) && rate_node[n]; }
  /// Moves frame f to node n (a cut).
  void move_frame(const Frame* f, int n);
  /// Registers the frames of an added component (a LoopCut) at the given nodes.
  void add_component(Component* c, const std::vector<int>& nodes);
};

/// What close_loops decided, for the index stage: the loop coordinates that become algebraic
/// (each gets a dummy derivative), by component and internal variable, with their start values
/// on the closed configuration.
struct Assembler::LoopPlan {
  std::map<const Component*, std::map<int, double>> dependent;  ///< internal index -> start
  /// Start values on the closed configuration, by variable name: every pose and position-level
  /// unknown. The solvers' first Newton iteration needs them: from the default poses (identity,
  /// every link along x) a loop's Jacobian is singular.
  std::unordered_map<std::string, double> start;
};

}  // namespace flexframe
