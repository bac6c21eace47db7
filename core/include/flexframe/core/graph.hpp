// Structural analysis of a DAE F(t, y, y') = 0: bipartite matching, block-lower-triangular
// (BLT) partitioning, structural singularity diagnosis and the structural index (Pantelides).
//
// Every algorithm here is iterative (explicit stacks and queues), so systems with hundreds of
// thousands of equations in a single chain do not exhaust the call stack. All functions are pure
// and deterministic: ties are broken by index order.
#pragma once

#include <string>
#include <vector>

namespace flexframe::graph {

/// Which variables, and which of their derivatives, each equation of a DAE depends on.
struct Incidence {
  int n_equations = 0;
  int n_variables = 0;
  /// Per variable: does y'_j appear in any equation (a state)? Must agree with `equations`.
  std::vector<bool> differential;
  /// One dependency of an equation: on y_j (`on_derivative == false`) or on y'_j.
  struct Entry {
    int variable;
    bool on_derivative;
  };
  /// Per equation, the variables it depends on. Duplicates are allowed and ignored.
  std::vector<std::vector<Entry>> equations;
};

/// A matching between rows and columns of a bipartite graph; -1 marks an unmatched vertex.
struct Matching {
  std::vector<int> row_to_col;
  std::vector<int> col_to_row;
  int size = 0;  ///< Number of matched pairs.
};

/// Result of `analyse_index`.
struct IndexAnalysis {
  /// True if the system is structurally singular (not square, or no perfect matching of
  /// equations to variables even when y_j and y'_j are lumped together).
  bool singular = false;
  /// Structural index: 0 (implicit ODE), 1, 2, ...; -1 if singular or if Pantelides needed
  /// `kMaxDifferentiations` or more differentiations of some equation (index > 10).
  int index = -1;
  /// When singular: equations / variables left unmatched by a maximum matching.
  std::vector<int> unmatched_equations, unmatched_variables;
  /// When singular (Dulmage-Mendelsohn): equations reachable by alternating paths from the
  /// unmatched equations, and variables reachable by alternating paths from the unmatched
  /// variables (both sorted, both including the unmatched ones themselves).
  std::vector<int> overdetermined_equations, underdetermined_variables;
  /// Per equation, how often Pantelides' algorithm differentiated it (all 0 when index <= 1).
  std::vector<int> differentiations;
  /// When index <= 1: the matching of equations (rows) to the highest-order unknowns (columns:
  /// y'_j for differential j, y_j for algebraic j). When singular: the maximum matching of
  /// equations to variables behind the unmatched sets. Empty otherwise.
  Matching matching;
  /// When index <= 1: BLT blocks of the index-1 system (see `blt`). Empty otherwise.
  std::vector<std::vector<int>> blocks;
};

/// Differentiation depth at which `analyse_index` gives up and reports index -1.
inline constexpr int kMaxDifferentiations = 10;

/// Maximum bipartite matching (Hopcroft-Karp). `adjacency_of_rows[r]` lists the columns in
/// [0, n_cols) adjacent to row r. Throws std::invalid_argument on an out-of-range column.
Matching maximum_matching(const std::vector<std::vector<int>>& adjacency_of_rows, int n_cols);

/// Block-lower-triangular partition for a perfect matching `m` of a square system: the strongly
/// connected components of the graph "row i -> row k whenever row i uses the column matched to
/// row k", in solve order (every block comes after all blocks it depends on). Each block is a
/// sorted list of row indices. Throws std::invalid_argument if `m` is not a perfect matching
/// of the rows and columns of `adjacency_of_rows`.
std::vector<std::vector<int>> blt(const std::vector<std::vector<int>>& adjacency_of_rows,
                                  const Matching& m);

/// Structural singularity and structural index of a DAE (see `IndexAnalysis`). Throws
/// std::invalid_argument if `incidence` is inconsistent (sizes, variable indices out of range,
/// or a `differential` flag that disagrees with the derivative dependencies).
IndexAnalysis analyse_index(const Incidence& incidence);

/// Block sizes in solve order, Dymola style: "{1,1,3,9}" ("{}" when there are no blocks).
std::string block_sizes(const std::vector<std::vector<int>>& blocks);

}  // namespace flexframe::graph
