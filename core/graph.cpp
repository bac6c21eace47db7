#include "flexframe/core/graph.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <stdexcept>

namespace flexframe::graph {
namespace {

using Adjacency = std::vector<std::vector<int>>;

/// A dependency on the `order`-th derivative of `variable`.
struct Term {
  int variable;
  int order;
  bool operator<(const Term& o) const {
    return variable != o.variable ? variable < o.variable : order < o.order;
  }
  bool operator==(const Term& o) const { return variable == o.variable && order == o.order; }
};

void require(bool condition, const char* message) {
  if (!condition) throw std::invalid_argument(std::string("flexframe::graph::") + message);
}

/// As above, with the message built by `what()` only on failure: these checks run once per
/// incidence entry, and building their messages every time was most of the analysis' run time.
template <class Message>
void require(bool condition, const Message& what) {
  if (!condition) throw std::invalid_argument("flexframe::graph::" + what());
}

/// Checks `in` and returns its dependencies as sorted, duplicate-free terms per equation.
std::vector<std::vector<Term>> normalised_terms(const Incidence& in) {
  require(in.n_equations >= 0 && in.n_variables >= 0, "analyse_index: negative size");
  require(static_cast<int>(in.equations.size()) == in.n_equations,
          "analyse_index: equations.size() != n_equations");
  require(static_cast<int>(in.differential.size()) == in.n_variables,
          "analyse_index: differential.size() != n_variables");
  std::vector<bool> derivative_used(in.n_variables, false);
  std::vector<std::vector<Term>> terms(in.n_equations);
  for (int i = 0; i < in.n_equations; ++i) {
    for (const Incidence::Entry& e : in.equations[i]) {
      require(e.variable >= 0 && e.variable < in.n_variables, [&] {
        return "analyse_index: equation " + std::to_string(i) + " uses variable " +
               std::to_string(e.variable) + ", out of range";
      });
      if (e.on_derivative) derivative_used[e.variable] = true;
      terms[i].push_back({e.variable, e.on_derivative ? 1 : 0});
    }
    std::sort(terms[i].begin(), terms[i].end());
    terms[i].erase(std::unique(terms[i].begin(), terms[i].end()), terms[i].end());
  }
  for (int j = 0; j < in.n_variables; ++j) {
    require(derivative_used[j] == in.differential[j], [&] {
      return "analyse_index: variable " + std::to_string(j) +
             (in.differential[j] ? " is marked differential but no equation uses its derivative"
                                 : " is marked algebraic but an equation uses its derivative");
    });
  }
  return terms;
}

/// Indices i in [0, marks.size()) with marks[i] set, in increasing order.
std::vector<int> marked(const std::vector<bool>& marks) {
  std::vector<int> out;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    if (marks[i]) out.push_back(static_cast<int>(i));
  }
  return out;
}

/// Fills the singular-system diagnosis of `r` from the maximum matching `m` of `structural`.
void diagnose_singular(const Adjacency& structural, int n_variables, const Matching& m,
                       IndexAnalysis& r) {
  const int n_equations = static_cast<int>(structural.size());
  r.singular = true;
  r.matching = m;
  Adjacency equations_of(n_variables);
  for (int i = 0; i < n_equations; ++i) {
    for (int j : structural[i]) equations_of[j].push_back(i);
  }
  // Over-determined part: from each unmatched equation, step to any of its variables and on to
  // the equation matched to it. (That variable is always matched, or `m` would not be maximum.)
  std::vector<bool> over(n_equations, false);
  std::vector<int> queue;
  for (int i = 0; i < n_equations; ++i) {
    if (m.row_to_col[i] == -1) {
      r.unmatched_equations.push_back(i);
      over[i] = true;
      queue.push_back(i);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    for (int j : structural[queue[q]]) {
      const int k = m.col_to_row[j];
      if (k != -1 && !over[k]) {
        over[k] = true;
        queue.push_back(k);
      }
    }
  }
  // Under-determined part: the same walk from each unmatched variable, with roles swapped.
  std::vector<bool> under(n_variables, false);
  queue.clear();
  for (int j = 0; j < n_variables; ++j) {
    if (m.col_to_row[j] == -1) {
      r.unmatched_variables.push_back(j);
      under[j] = true;
      queue.push_back(j);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    for (int i : equations_of[queue[q]]) {
      const int k = m.row_to_col[i];
      if (k != -1 && !under[k]) {
        under[k] = true;
        queue.push_back(k);
      }
    }
  }
  r.overdetermined_equations = marked(over);
  r.underdetermined_variables = marked(under);
}

/// Pantelides' algorithm, starting from the maximum (not perfect) index-1 matching `m`.
/// Equation i, differentiated d_i times, depends on order (o + d_i) of every term (j, o) of it;
/// variable j's highest order h_j starts at 1 (differential) or 0 (algebraic). The matching
/// pairs equations with the highest derivatives of variables: i ~ j iff some o + d_i == h_j.
/// When no augmenting path leaves an unmatched equation, the equations and variables visited
/// form a structurally singular subset: differentiate them (d_i++, h_j++) and retry. Matched
/// pairs stay valid, because both ends of a visited pair are raised together.
void pantelides(const std::vector<std::vector<Term>>& terms, const std::vector<bool>& differential,
                Matching m, IndexAnalysis& r) {
  const int n_equations = static_cast<int>(terms.size());
  const int n_variables = static_cast<int>(differential.size());
  std::vector<int>& diff = r.differentiations;
  std::vector<int> order(n_variables);
  for (int j = 0; j < n_variables; ++j) order[j] = differential[j] ? 1 : 0;

  std::vector<bool> var_seen(n_variables, false);
  std::vector<int> seen_equations, seen_variables;
  struct Frame {
    int equation;
    std::size_t next;  // Index into terms[equation] of the term being explored.
  };
  std::vector<Frame> stack;
  // Depth-first search for an augmenting path from the unmatched equation `root`; on failure the
  // visited equations and variables are left in seen_equations / seen_variables.
  auto augment = [&](int root) {
    for (int j : seen_variables) var_seen[j] = false;
    seen_equations.assign(1, root);
    seen_variables.clear();
    stack.assign(1, {root, 0});
    while (!stack.empty()) {
      Frame& f = stack.back();
      const std::vector<Term>& row = terms[f.equation];
      for (; f.next < row.size(); ++f.next) {
        const Term& t = row[f.next];
        if (t.order + diff[f.equation] == order[t.variable] && !var_seen[t.variable]) break;
      }
      if (f.next == row.size()) {
        stack.pop_back();
        if (!stack.empty()) ++stack.back().next;
        continue;
      }
      const int j = row[f.next].variable;
      var_seen[j] = true;
      seen_variables.push_back(j);
      const int owner = m.col_to_row[j];
      if (owner == -1) {
        for (const Frame& s : stack) {
          const int col = terms[s.equation][s.next].variable;
          m.row_to_col[s.equation] = col;
          m.col_to_row[col] = s.equation;
        }
        ++m.size;
        return true;
      }
      seen_equations.push_back(owner);  // Never seen before: it is reached only through j.
      stack.push_back({owner, 0});      // Invalidates f, which is not used again.
    }
    return false;
  };

  int max_diff = 0;
  for (int k = 0; k < n_equations; ++k) {
    while (m.row_to_col[k] == -1 && !augment(k)) {
      for (int i : seen_equations) max_diff = std::max(max_diff, ++diff[i]);
      for (int j : seen_variables) ++order[j];
      if (max_diff >= kMaxDifferentiations) {
        r.index = -1;
        return;
      }
    }
  }
  r.index = 1 + max_diff;
}

}  // namespace

Matching maximum_matching(const Adjacency& adjacency_of_rows, int n_cols) {
  const int n_rows = static_cast<int>(adjacency_of_rows.size());
  require(n_cols >= 0, "maximum_matching: negative n_cols");
  for (int r = 0; r < n_rows; ++r) {
    for (int c : adjacency_of_rows[r]) {
      require(c >= 0 && c < n_cols, [&] {
        return "maximum_matching: row " + std::to_string(r) + " has column " + std::to_string(c) +
               ", out of range";
      });
    }
  }
  Matching m;
  m.row_to_col.assign(n_rows, -1);
  m.col_to_row.assign(n_cols, -1);
  constexpr int kUnreached = std::numeric_limits<int>::max();
  std::vector<int> layer(n_rows), queue, stack;
  std::vector<std::size_t> next(n_rows);
  while (true) {
    // Breadth-first: layer the rows by alternating-path distance from the free rows.
    queue.clear();
    for (int r = 0; r < n_rows; ++r) {
      layer[r] = m.row_to_col[r] == -1 ? 0 : kUnreached;
      if (layer[r] == 0) queue.push_back(r);
    }
    bool found_free_col = false;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int r = queue[q];
      for (int c : adjacency_of_rows[r]) {
        const int owner = m.col_to_row[c];
        if (owner == -1) {
          found_free_col = true;
        } else if (layer[owner] == kUnreached) {
          layer[owner] = layer[r] + 1;
          queue.push_back(owner);
        }
      }
    }
    if (!found_free_col) return m;
    // Depth-first along the layers: a maximal set of disjoint augmenting paths.
    std::fill(next.begin(), next.end(), 0);
    for (int root = 0; root < n_rows; ++root) {
      if (m.row_to_col[root] != -1) continue;
      stack.assign(1, root);
      while (!stack.empty()) {
        const int r = stack.back();
        const std::vector<int>& row = adjacency_of_rows[r];
        if (next[r] == row.size()) {  // Dead end: never enter this row again in this phase.
          layer[r] = kUnreached;
          stack.pop_back();
          if (!stack.empty()) ++next[stack.back()];
          continue;
        }
        const int owner = m.col_to_row[row[next[r]]];
        if (owner == -1) {  // Free column: flip the path held on the stack.
          for (int s : stack) {
            const int c = adjacency_of_rows[s][next[s]];
            m.row_to_col[s] = c;
            m.col_to_row[c] = s;
          }
          ++m.size;
          stack.clear();
        } else if (layer[owner] != kUnreached && layer[owner] == layer[r] + 1) {
          stack.push_back(owner);
        } else {
          ++next[r];
        }
      }
    }
  }
}

std::vector<std::vector<int>> blt(const Adjacency& adjacency_of_rows, const Matching& m) {
  const int n = static_cast<int>(adjacency_of_rows.size());
  require(static_cast<int>(m.row_to_col.size()) == n &&
              static_cast<int>(m.col_to_row.size()) == n && m.size == n,
          [&] {
            return "blt: the matching is not perfect for a square system of " + std::to_string(n);
          });
  for (int i = 0; i < n; ++i) {
    const int c = m.row_to_col[i];
    require(c >= 0 && c < n && m.col_to_row[c] == i,
            [&] { return "blt: inconsistent matching at row " + std::to_string(i); });
    for (int col : adjacency_of_rows[i]) {
      require(col >= 0 && col < n, [&] {
        return "blt: row " + std::to_string(i) + " has column " + std::to_string(col) +
               ", out of range";
      });
    }
  }
  // Tarjan's algorithm with an explicit call stack. A component is emitted only after every
  // component reachable from it, i.e. after everything it depends on: that is solve order.
  std::vector<std::vector<int>> blocks;
  std::vector<int> number(n, -1), low(n), call, component;
  std::vector<std::size_t> next(n, 0);
  std::vector<bool> on_stack(n, false);
  int counter = 0;
  auto open = [&](int v) {
    number[v] = low[v] = counter++;
    component.push_back(v);
    on_stack[v] = true;
    call.push_back(v);
  };
  for (int root = 0; root < n; ++root) {
    if (number[root] != -1) continue;
    open(root);
    while (!call.empty()) {
      const int v = call.back();
      if (next[v] < adjacency_of_rows[v].size()) {
        const int w = m.col_to_row[adjacency_of_rows[v][next[v]++]];
        if (number[w] == -1) {
          open(w);
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], number[w]);
        }
        continue;
      }
      call.pop_back();
      if (!call.empty()) low[call.back()] = std::min(low[call.back()], low[v]);
      if (low[v] != number[v]) continue;
      std::vector<int> block;
      int w;
      do {
        w = component.back();
        component.pop_back();
        on_stack[w] = false;
        block.push_back(w);
      } while (w != v);
      std::sort(block.begin(), block.end());
      blocks.push_back(std::move(block));
    }
  }
  return blocks;
}

IndexAnalysis analyse_index(const Incidence& incidence) {
  const std::vector<std::vector<Term>> terms = normalised_terms(incidence);
  const int n_equations = incidence.n_equations;
  const int n_variables = incidence.n_variables;
  IndexAnalysis r;
  r.differentiations.assign(n_equations, 0);

  // `structural`: i ~ j if equation i uses y_j or y'_j. `highest`: i ~ j if it uses y'_j for a
  // differential j, or y_j for an algebraic j. Terms are sorted, so both lists come out sorted.
  Adjacency structural(n_equations), highest(n_equations);
  for (int i = 0; i < n_equations; ++i) {
    for (const Term& t : terms[i]) {
      if (structural[i].empty() || structural[i].back() != t.variable) {
        structural[i].push_back(t.variable);
      }
      if (t.order == (incidence.differential[t.variable] ? 1 : 0)) highest[i].push_back(t.variable);
    }
  }
  const Matching lumped = maximum_matching(structural, n_variables);
  if (n_equations != n_variables || lumped.size != n_equations) {
    diagnose_singular(structural, n_variables, lumped, r);
    return r;
  }

  Matching m = maximum_matching(highest, n_variables);
  if (m.size == n_equations) {
    const bool any_algebraic =
        std::find(incidence.differential.begin(), incidence.differential.end(), false) !=
        incidence.differential.end();
    r.index = any_algebraic ? 1 : 0;
    r.blocks = blt(highest, m);
    r.matching = std::move(m);
    return r;
  }
  pantelides(terms, incidence.differential, std::move(m), r);
  return r;
}

std::string block_sizes(const std::vector<std::vector<int>>& blocks) {
  std::string out = "{";
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (b > 0) out += ',';
    out += std::to_string(blocks[b].size());
  }
  return out + "}";
}

}  // namespace flexframe::graph
