#include "flexframe/core/graph.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace flexframe::graph {
namespace {

using Adjacency = std::vector<std::vector<int>>;
using Blocks = std::vector<std::vector<int>>;

/// Builds an Incidence from per-equation entries; `differential` is derived from the entries.
Incidence make_incidence(int n_variables, std::vector<std::vector<Incidence::Entry>> equations) {
  Incidence in;
  in.n_equations = static_cast<int>(equations.size());
  in.n_variables = n_variables;
  in.differential.assign(n_variables, false);
  for (const auto& eq : equations) {
    for (const Incidence::Entry& e : eq) {
      if (e.on_derivative) in.differential[e.variable] = true;
    }
  }
  in.equations = std::move(equations);
  return in;
}

constexpr bool kY = false;  // depends on y_j
constexpr bool kYp = true;  // depends on y'_j

// Rows r0 {c0, c1}, r1 {c0}, r2 {c1, c2}. Greedy in index order takes r0-c0 and r2-c1 and leaves
// r1 stuck; the augmenting path r1 -> c0 -> r0 -> c1 -> r2 -> c2 gives the perfect matching
// r0-c1, r1-c0, r2-c2 (the only perfect one: r1 must take c0, so r0 takes c1, r2 takes c2).
TEST(MaximumMatching, GreedyFailsButAugmentingPathGivesPerfectMatching) {
  const Matching m = maximum_matching({{0, 1}, {0}, {1, 2}}, 3);
  EXPECT_EQ(m.size, 3);
  EXPECT_EQ(m.row_to_col, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(m.col_to_row, (std::vector<int>{1, 0, 2}));
}

// Rows r0 {c0}, r1 {c0}, over 2 columns: only one pair fits; index order matches r0.
TEST(MaximumMatching, DeficientGraphLeavesUnmatchedVertices) {
  const Matching m = maximum_matching({{0}, {0}}, 2);
  EXPECT_EQ(m.size, 1);
  EXPECT_EQ(m.row_to_col, (std::vector<int>{0, -1}));
  EXPECT_EQ(m.col_to_row, (std::vector<int>{0, -1}));
  EXPECT_THROW(maximum_matching({{2}}, 2), std::invalid_argument);
}

// Row i uses {c_i, c_{i+1}} (i < n-1), the last row only c_0. The first phase matches r_i-c_i for
// i < n-1 and leaves the last row; its only augmenting path runs through all n rows and ends at
// c_{n-1}, so it must be followed without recursion. Result: r_i-c_{i+1}, last row-c_0.
TEST(MaximumMatching, LongAugmentingPathDoesNotRecurse) {
  const int n = 200000;
  Adjacency rows(n);
  for (int i = 0; i + 1 < n; ++i) rows[i] = {i, i + 1};
  rows[n - 1] = {0};
  const Matching m = maximum_matching(rows, n);
  ASSERT_EQ(m.size, n);
  EXPECT_EQ(m.row_to_col[0], 1);
  EXPECT_EQ(m.row_to_col[n - 2], n - 1);
  EXPECT_EQ(m.row_to_col[n - 1], 0);
  // Row i uses c_i (matched to row i-1) and row 0 uses c_0 (matched to the last row), so the
  // dependencies form the path n-2 -> ... -> 0 -> n-1: singletons {n-1}, {0}, {1}, ..., {n-2}.
  const Blocks blocks = blt(rows, m);
  ASSERT_EQ(blocks.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(blocks[0], std::vector<int>{n - 1});
  for (int i = 1; i < n; ++i) ASSERT_EQ(blocks[i], std::vector<int>{i - 1});
}

// Row i uses c_i and c_{(i+1) mod n}, matched diagonally: i depends on i+1 and the last row on
// row 0, one cycle through all rows, found by a depth-first search n levels deep: a single block.
TEST(Blt, LongCycleIsOneBlock) {
  const int n = 200000;
  Adjacency rows(n);
  for (int i = 0; i < n; ++i) rows[i] = {i, (i + 1) % n};
  const Matching m = maximum_matching(rows, n);
  ASSERT_EQ(m.size, n);
  const Blocks blocks = blt(rows, m);
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_EQ(block_sizes(blocks), "{200000}");
  EXPECT_EQ(blocks[0].front(), 0);
  EXPECT_EQ(blocks[0].back(), n - 1);
}

// Row i uses c_{i-1} and c_i, matched diagonally: i depends on i-1 only, so the blocks are the
// singletons {0}, {1}, ..., {4} in this order.
TEST(Blt, LowerTriangularChainGivesSingletonsInOrder) {
  const Adjacency rows{{0}, {0, 1}, {1, 2}, {2, 3}, {3, 4}};
  const Blocks blocks = blt(rows, maximum_matching(rows, 5));
  EXPECT_EQ(blocks, (Blocks{{0}, {1}, {2}, {3}, {4}}));
  EXPECT_EQ(block_sizes(blocks), "{1,1,1,1,1}");
}

// Row i uses c_i and c_{i+1}: i depends on i+1, so the solve order is reversed: {4}, ..., {0}.
TEST(Blt, UpperTriangularChainGivesReversedSingletons) {
  const Adjacency rows{{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4}};
  const Blocks blocks = blt(rows, maximum_matching(rows, 5));
  EXPECT_EQ(blocks, (Blocks{{4}, {3}, {2}, {1}, {0}}));
}

// r0 {c0, c1} is a tail depending on the 2-cycle r1 {c1, c2}, r2 {c1, c2}. Matching r0-c0,
// r1-c1, r2-c2; edges r0->r1, r1->r2, r2->r1. Solve the cycle {1,2} first, then {0}: "{2,1}".
TEST(Blt, TwoCycleComesBeforeTheTailThatUsesIt) {
  const Adjacency rows{{0, 1}, {1, 2}, {1, 2}};
  const Matching m = maximum_matching(rows, 3);
  ASSERT_EQ(m.size, 3);
  const Blocks blocks = blt(rows, m);
  EXPECT_EQ(blocks, (Blocks{{1, 2}, {0}}));
  EXPECT_EQ(block_sizes(blocks), "{2,1}");
}

TEST(Blt, RejectsImperfectMatching) {
  const Adjacency rows{{0}, {0}};
  EXPECT_THROW(blt(rows, maximum_matching(rows, 2)), std::invalid_argument);
}

TEST(BlockSizes, FormatsLikeDymola) {
  EXPECT_EQ(block_sizes({}), "{}");
  EXPECT_EQ(block_sizes({{0}, {1}, {2, 3, 4}, {5, 6, 7, 8, 9, 10, 11, 12, 13}}), "{1,1,3,9}");
}

// Pendulum in minimal coordinates, variables phi (0), w (1), both states:
//   e0: phi' = w               -> {phi', w}
//   e1: w' = -g/L sin(phi)     -> {w', phi}
// Index-1 unknowns phi', w': e0-phi', e1-w' is perfect and nothing is algebraic: index 0.
// States are known in the index-1 system, so there are no edges: blocks {0}, {1}.
TEST(AnalyseIndex, MinimalCoordinatePendulumIsAnOde) {
  const IndexAnalysis a =
      analyse_index(make_incidence(2, {{{0, kYp}, {1, kY}}, {{1, kYp}, {0, kY}}}));
  EXPECT_FALSE(a.singular);
  EXPECT_EQ(a.index, 0);
  EXPECT_EQ(a.matching.row_to_col, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.blocks, (Blocks{{0}, {1}}));
  EXPECT_EQ(a.differentiations, (std::vector<int>{0, 0}));
}

// Variables y (0, state), x (1, algebraic):
//   e0: y' = -x     -> {y', x}
//   e1: x = y^2     -> {x, y}
// Index-1 unknowns y', x: e1 must take x, e0 takes y': perfect, with an algebraic: index 1.
// e0 uses x (matched to e1), so e1 is solved first: blocks {1}, {0}.
TEST(AnalyseIndex, AlgebraicVariableGivesIndexOne) {
  const IndexAnalysis a =
      analyse_index(make_incidence(2, {{{0, kYp}, {1, kY}}, {{1, kY}, {0, kY}}}));
  EXPECT_FALSE(a.singular);
  EXPECT_EQ(a.index, 1);
  EXPECT_EQ(a.matching.row_to_col, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.blocks, (Blocks{{1}, {0}}));
}

// Cartesian pendulum, variables x 0, y 1, u 2, v 3, lambda 4:
//   e0: x' = u   e1: y' = v   e2: u' = -lambda x   e3: v' = -lambda y - g   e4: x^2 + y^2 = L^2
// Lumped: e0-u, e1-v, e2-lambda, e3-y, e4-x is perfect, so not singular. Index-1 unknowns
// x', y', u', v', lambda: e4 uses none of them, so Pantelides runs. Step 1: e4 alone is singular,
// differentiate it (2x x' + 2y y' = 0). Step 2: e4' reaches x', y', matched to e0, e1, which use
// no other unknown: differentiate e4, e0, e1 (x'' = u', ...). Step 3: e4'' -> x'' -> e0' -> u' ->
// e2 -> lambda (free): done. Differentiations {1,1,0,0,2}; index 1 + 2 = 3.
TEST(AnalyseIndex, CartesianPendulumHasIndexThree) {
  const IndexAnalysis a = analyse_index(make_incidence(5, {{{0, kYp}, {2, kY}},
                                                           {{1, kYp}, {3, kY}},
                                                           {{2, kYp}, {4, kY}, {0, kY}},
                                                           {{3, kYp}, {4, kY}, {1, kY}},
                                                           {{0, kY}, {1, kY}}}));
  EXPECT_FALSE(a.singular);
  EXPECT_EQ(a.index, 3);
  EXPECT_EQ(a.differentiations, (std::vector<int>{1, 1, 0, 0, 2}));
  EXPECT_TRUE(a.blocks.empty());
}

// x_0 = sin(t), x_i = x_{i-1}' for i = 1..m (x_m algebraic, the others states): getting x_m needs
// m differentiations of e0, and x_m' one more, so the index is m + 1 with e_i differentiated
// m - i times. m = 9 gives index 10 (still reported); m = 10 hits the cap: -1.
Incidence derivative_chain(int m) {
  std::vector<std::vector<Incidence::Entry>> eqs{{{0, kY}}};
  for (int i = 1; i <= m; ++i) eqs.push_back({{i, kY}, {i - 1, kYp}});
  return make_incidence(m + 1, eqs);
}

TEST(AnalyseIndex, DerivativeChainIndexAndCap) {
  const IndexAnalysis two = analyse_index(derivative_chain(2));
  EXPECT_EQ(two.index, 3);
  EXPECT_EQ(two.differentiations, (std::vector<int>{2, 1, 0}));
  const IndexAnalysis nine = analyse_index(derivative_chain(9));
  EXPECT_FALSE(nine.singular);
  EXPECT_EQ(nine.index, 10);
  EXPECT_EQ(nine.differentiations[0], 9);
  const IndexAnalysis ten = analyse_index(derivative_chain(10));
  EXPECT_FALSE(ten.singular);
  EXPECT_EQ(ten.index, -1);
}

// Three equations that all use only variable 0 of three: a maximum matching pairs e0-v0 and
// leaves e1, e2, v1, v2 unmatched. From e1 or e2 the alternating path v0 -> e0 makes all three
// equations over-determined; v1 and v2 appear in no equation, so they alone are under-determined.
TEST(AnalyseIndex, ThreeEquationsOnOneVariableAreSingular) {
  const IndexAnalysis a = analyse_index(make_incidence(3, {{{0, kY}}, {{0, kY}}, {{0, kY}}}));
  EXPECT_TRUE(a.singular);
  EXPECT_EQ(a.index, -1);
  EXPECT_EQ(a.unmatched_equations, (std::vector<int>{1, 2}));
  EXPECT_EQ(a.unmatched_variables, (std::vector<int>{1, 2}));
  EXPECT_EQ(a.overdetermined_equations, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(a.underdetermined_variables, (std::vector<int>{1, 2}));
}

// e0 {v0}, e1 {v0}, e2 {v1, v2}: matching e0-v0, e2-v1; e1 and v2 unmatched. Over-determined:
// e1 -> v0 -> e0, so {e0, e1} (not e2). Under-determined: v2 -> e2 -> v1, so {v1, v2} (not v0).
TEST(AnalyseIndex, DulmageMendelsohnSeparatesOverAndUnderDeterminedParts) {
  const IndexAnalysis a =
      analyse_index(make_incidence(3, {{{0, kY}}, {{0, kYp}}, {{1, kY}, {2, kY}}}));
  EXPECT_TRUE(a.singular);
  EXPECT_EQ(a.unmatched_equations, (std::vector<int>{1}));
  EXPECT_EQ(a.unmatched_variables, (std::vector<int>{2}));
  EXPECT_EQ(a.overdetermined_equations, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.underdetermined_variables, (std::vector<int>{1, 2}));
}

// Two equations in three variables can never be matched perfectly: v2 (unused) is left over.
TEST(AnalyseIndex, NonSquareSystemIsSingular) {
  const IndexAnalysis a = analyse_index(make_incidence(3, {{{0, kY}, {1, kY}}, {{1, kY}}}));
  EXPECT_TRUE(a.singular);
  EXPECT_TRUE(a.unmatched_equations.empty());
  EXPECT_EQ(a.unmatched_variables, (std::vector<int>{2}));
  EXPECT_TRUE(a.overdetermined_equations.empty());
  EXPECT_EQ(a.underdetermined_variables, (std::vector<int>{2}));
}

TEST(AnalyseIndex, RejectsInconsistentInput) {
  Incidence in = make_incidence(1, {{{0, kYp}}});
  in.differential[0] = false;  // y'_0 is used, yet marked algebraic.
  EXPECT_THROW(analyse_index(in), std::invalid_argument);
  in = make_incidence(1, {{{1, kY}}});  // Variable out of range.
  EXPECT_THROW(analyse_index(in), std::invalid_argument);
}

// x_0 = 1, x_i = x_{i-1}: all algebraic, equation i matched to x_i and depending on i-1, so
// index 1 and n singleton blocks. Listing the equations in reverse order as well makes the
// depth-first search of the BLT run down the whole chain.
TEST(AnalyseIndex, LongChainRunsWithoutStackOverflow) {
  const int n = 200000;
  std::vector<std::vector<Incidence::Entry>> eqs(n), reversed(n);
  eqs[0] = {{0, kY}};
  for (int i = 1; i < n; ++i) eqs[i] = {{i, kY}, {i - 1, kY}};
  for (int i = 0; i < n; ++i) reversed[n - 1 - i] = eqs[i];
  const IndexAnalysis a = analyse_index(make_incidence(n, eqs));
  EXPECT_FALSE(a.singular);
  EXPECT_EQ(a.index, 1);
  ASSERT_EQ(a.blocks.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) ASSERT_EQ(a.blocks[i], std::vector<int>{i});

  const IndexAnalysis b = analyse_index(make_incidence(n, reversed));
  EXPECT_EQ(b.index, 1);
  ASSERT_EQ(b.blocks.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) ASSERT_EQ(b.blocks[i], std::vector<int>{n - 1 - i});
}

}  // namespace
}  // namespace flexframe::graph
