#include "core/assembler.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "core/errors.hpp"
#include "core/graph.hpp"

namespace flexframe {

namespace {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) {
    for (int i = 0; i < n; ++i) parent_[i] = i;
  }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<int> parent_;
};

const char* const kPotentialNames[] = {"r_0", "R.T", "v_0", "w", "a_0", "z"};

/// Names of the 24 potentials of frame `path`, Modelica-style.
std::vector<std::string> potential_names(const std::string& path) {
  std::vector<std::string> n;
  for (int field = 0; field < 6; ++field) {
    if (field == 1) {
      for (int i = 1; i <= 3; ++i)
        for (int j = 1; j <= 3; ++j)
          n.push_back(path + ".R.T[" + std::to_string(i) + "," + std::to_string(j) + "]");
    } else {
      for (int i = 1; i <= 3; ++i)
        n.push_back(path + "." + kPotentialNames[field] + "[" + std::to_string(i) + "]");
    }
  }
  return n;
}

std::string join(const std::vector<std::string>& items, const std::string& sep,
                 std::size_t limit = 1000) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < limit; ++i) s += (i ? sep : "") + items[i];
  if (items.size() > limit) s += sep + "... (" + std::to_string(items.size() - limit) + " more)";
  return s;
}

/// Name order with digit runs compared as numbers: rev2 < rev10.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && std::isdigit(static_cast<unsigned char>(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(static_cast<unsigned char>(b[j1]))) ++j1;
      const std::string da = a.substr(i, i1 - i), db = b.substr(j, j1 - j);
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

/// The kinematic spanning forest over the nodes.
struct Forest {
  explicit Forest(int n_nodes) : trees(n_nodes), adjacency(n_nodes) {}
  UnionFind trees;
  std::vector<std::vector<std::pair<int, const Component*>>> adjacency;

  /// Components on the tree path from node a to node b (breadth-first; a and b in one tree).
  std::vector<const Component*> path(int a, int b) const {
    std::vector<int> previous(adjacency.size(), -2);
    std::vector<const Component*> via(adjacency.size(), nullptr);
    std::vector<int> queue{a};
    previous[a] = -1;
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const int n = queue[k];
      for (auto [m, c] : adjacency[n]) {
        if (previous[m] != -2) continue;
        previous[m] = n;
        via[m] = c;
        queue.push_back(m);
      }
    }
    std::vector<const Component*> out;
    for (int n = b; n != a && n >= 0; n = previous[n]) out.push_back(via[n]);
    std::reverse(out.begin(), out.end());
    return out;
  }
};

[[noreturn]] void throw_loop(const std::vector<const Component*>& members, const Frame& closing) {
  std::vector<std::string> names;
  for (const Component* c : members) names.push_back(c->name());
  throw ModelError("closed kinematic loop through " + join(names, " -> ") + " (closing at " +
                   closing.path() + ")" +
                   ": closed loops are not supported yet (the assembler refuses loop cuts); open "
                   "the loop by removing one joint or replacing it by a force element");
}

}  // namespace

void Assembler::split_dense_rows(Dae::Slot& slot) {
  const std::vector<int>& dense = slot.component->dense_equations();
  slot.n_dense = static_cast<int>(dense.size());
  if (dense.empty()) return;
  std::vector<int> row_of(slot.component->n_equations(), -1);
  for (std::size_t k = 0; k < dense.size(); ++k) row_of.at(dense[k]) = static_cast<int>(k);
  std::vector<Dae::JacEntry> kept;
  for (const Dae::JacEntry& e : slot.jac) {
    if (row_of[e.local_eq] < 0)
      kept.push_back(e);
    else
      slot.dense_jac.push_back({row_of[e.local_eq], e.local_var, e.pos, e.scale});
  }
  slot.jac.swap(kept);
}

void Assembler::colour_columns(Dae::Slot& slot) {
  // Greedy colouring of the column-intersection graph, columns in index order: two local
  // variables conflict when one equation uses both, and column j takes the smallest colour
  // none of its conflicting, already coloured columns has.
  //
  // Walking every row of j and every column of those rows costs Σ_rows length², quadratic for
  // a long row (a flexible body's balance equations use all N coordinates). So a row longer than
  // `long_row` keeps the set of colours it holds as a bit set instead, and j's smallest free
  // colour is found 64 colours at a time. Long rows number at most nnz / long_row, and a set
  // needs at most n_local / 64 words, so with long_row >= n_local / 64 the sets take at most nnz
  // words. The colours are the same as walking every row.
  const int n = static_cast<int>(slot.global.size());
  const int m = slot.component->n_equations();
  const int nnz = static_cast<int>(slot.jac.size());
  // the pattern as compressed rows and compressed columns
  std::vector<int> row_start(m + 1, 0), col_start(n + 1, 0);
  for (const auto& e : slot.jac) {
    ++row_start[e.local_eq + 1];
    ++col_start[e.local_var + 1];
  }
  for (int i = 0; i < m; ++i) row_start[i + 1] += row_start[i];
  for (int j = 0; j < n; ++j) col_start[j + 1] += col_start[j];
  std::vector<int> cols_of(nnz), rows_of(nnz);
  {
    std::vector<int> next_row(row_start.begin(), row_start.end() - 1);
    std::vector<int> next_col(col_start.begin(), col_start.end() - 1);
    for (const auto& e : slot.jac) {
      cols_of[next_row[e.local_eq]++] = e.local_var;
      rows_of[next_col[e.local_var]++] = e.local_eq;
    }
  }
  const int long_row = std::max(64, n / 64);
  std::vector<int> set_of(m, -1);  // row -> its colour set, if the row is long
  std::vector<std::vector<std::uint64_t>> colour_sets;
  for (int i = 0; i < m; ++i)
    if (row_start[i + 1] - row_start[i] > long_row) {
      set_of[i] = static_cast<int>(colour_sets.size());
      colour_sets.emplace_back();
    }

  std::vector<int> colour(n, -1), taken_by(n + 1, -1);
  std::vector<const std::vector<std::uint64_t>*> sets;  // the long rows of column j
  slot.n_colors = 0;
  for (int j = 0; j < n; ++j) {
    if (col_start[j] == col_start[j + 1]) continue;
    sets.clear();
    for (int p = col_start[j]; p < col_start[j + 1]; ++p) {
      const int row = rows_of[p];
      if (set_of[row] >= 0) {
        sets.push_back(&colour_sets[set_of[row]]);
        continue;
      }
      for (int q = row_start[row]; q < row_start[row + 1]; ++q)
        if (colour[cols_of[q]] >= 0) taken_by[colour[cols_of[q]]] = j;
    }
    int c = -1;
    for (std::size_t w = 0; c < 0; ++w) {
      std::uint64_t held = 0;  // colours 64·w .. 64·w + 63 held by a long row of j
      for (const auto* set : sets)
        if (w < set->size()) held |= (*set)[w];
      for (std::uint64_t free = ~held; free != 0 && c < 0; free &= free - 1) {
        const int candidate = 64 * static_cast<int>(w) + __builtin_ctzll(free);
        if (taken_by[candidate] != j) c = candidate;
      }
    }
    colour[j] = c;
    slot.n_colors = std::max(slot.n_colors, c + 1);
    slot.seeds.emplace_back(c, j);
    for (int p = col_start[j]; p < col_start[j + 1]; ++p)
      if (set_of[rows_of[p]] >= 0) {
        auto& set = colour_sets[set_of[rows_of[p]]];
        if (set.size() <= static_cast<std::size_t>(c / 64)) set.resize(c / 64 + 1, 0);
        set[c / 64] |= std::uint64_t{1} << (c % 64);
      }
  }
  std::sort(slot.seeds.begin(), slot.seeds.end());
  for (auto& e : slot.jac) e.color = colour[e.local_var];
  std::sort(slot.jac.begin(), slot.jac.end(),
            [](const auto& a, const auto& b) { return a.color < b.color; });
}

Dae assemble(Model& model, const std::string& model_name, const AssembleOptions& options) {
  return Assembler::run(model, model_name, options);
}

/// Stage results passed on: the connection sets as nodes.
struct Assembler::Topology {
  std::vector<Component*> components;  ///< canonical order (by name, digits as numbers)
  std::vector<const Frame*> frames;    ///< every frame of every component, in that order
  std::unordered_map<const Frame*, int> frame_id;
  std::vector<int> node_of;                   ///< frame -> node
  std::vector<std::vector<int>> node_frames;  ///< node -> its frames
  Vec3d gravity = Vec3d::Zero();
  const Component* world = nullptr;
  int n_nodes() const { return static_cast<int>(node_frames.size()); }
  int node(const Frame* f) const { return node_of[frame_id.at(f)]; }
};

Dae Assembler::run(Model& model, const std::string& model_name, const AssembleOptions& options) {
  Dae dae;
  dae.report_.model_name = model_name;
  const Topology t = topology(model, dae.report_);
  const std::set<const Component*> roots = spanning_forest(t, dae.report_);
  for (Component* c : t.components) c->prepare(roots.count(c) > 0, t.gravity);  // declare
  index(t, dae);
  const graph::Incidence incidence = pattern(dae);
  const graph::IndexAnalysis analysis = check_structure(incidence, dae);
  classify(incidence, analysis, dae);
  scatter(reduce(incidence, options.reduce, dae), dae);
  outputs(model, dae);
  return dae;
}

Assembler::Topology Assembler::topology(Model& model, StructureReport& report) {
  const std::string& model_name = report.model_name;
  Topology t;
  // Canonical order: components by name, so that the DAE (and every result, to the last bit)
  // does not depend on the order in which components were added or connections written.
  for (const auto& c : model.components()) t.components.push_back(c.get());
  std::sort(t.components.begin(), t.components.end(), [](const Component* a, const Component* b) {
    return natural_less(a->name(), b->name());
  });
  report.n_components = static_cast<int>(t.components.size());
  report.n_connections = static_cast<int>(model.connections().size());
  if (t.components.empty()) throw ModelError(model_name + ": the model has no components");

  std::vector<const Frame*>& frames = t.frames;
  std::unordered_map<const Frame*, int>& frame_id = t.frame_id;
  for (Component* c : t.components)
    for (const Frame* f : c->frames()) {
      frame_id[f] = static_cast<int>(frames.size());
      frames.push_back(f);
    }
  UnionFind sets(static_cast<int>(frames.size()));
  std::vector<bool> connected(frames.size(), false);
  for (auto [a, b] : model.connections()) {
    sets.unite(frame_id.at(a), frame_id.at(b));
    connected[frame_id.at(a)] = connected[frame_id.at(b)] = true;
  }
  std::vector<std::string> unconnected;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (!connected[i] && !frames[i]->optional()) unconnected.push_back(frames[i]->path());
  if (!unconnected.empty())
    throw ModelError(
        join(unconnected, ", ") + ": frame" + (unconnected.size() > 1 ? "s are" : " is") +
        " not connected; connect it (only World, RigidBody and BodyShape frames may stay open)");

  std::vector<int>& node_of = t.node_of;
  std::vector<std::vector<int>>& node_frames = t.node_frames;
  node_of.resize(frames.size());
  {
    std::unordered_map<int, int> node_of_set;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const int s = sets.find(static_cast<int>(i));
      auto [it, added] = node_of_set.emplace(s, static_cast<int>(node_frames.size()));
      if (added) node_frames.emplace_back();
      node_of[i] = it->second;
      node_frames[it->second].push_back(static_cast<int>(i));
    }
  }
  report.n_nodes = t.n_nodes();

  const Component*& world = t.world;
  for (Component* c : t.components) {
    if (!c->gravity()) continue;
    if (world)
      throw ModelError(c->name() + ": a second World (the first is " + world->name() +
                       "); a model has one World");
    world = c;
    t.gravity = *c->gravity();
  }
  {
    std::ostringstream g;
    if (world)
      g << "(" << t.gravity(0) << ", " << t.gravity(1) << ", " << t.gravity(2) << ") m/s² from "
        << world->name();
    else
      g << "none (the model has no World)";
    report.gravity = g.str();
  }

  return t;
}

std::set<const Component*> Assembler::spanning_forest(const Topology& t, StructureReport& report) {
  std::set<const Component*> roots;
  Forest forest(t.n_nodes());
  for (Component* c : t.components)
    for (const Link& l : c->links()) {
      if (l.kind != Link::Kind::kEdge) continue;
      const int na = t.node(l.a), nb = t.node(l.b);
      if (forest.trees.find(na) == forest.trees.find(nb)) {
        auto members = forest.path(na, nb);
        members.push_back(c);
        throw_loop(members, *l.b);
      }
      forest.trees.unite(na, nb);
      forest.adjacency[na].emplace_back(nb, c);
      forest.adjacency[nb].emplace_back(na, c);
    }
  std::map<int, std::vector<std::pair<const Component*, int>>> sources;
  std::map<int, std::vector<const Component*>> candidates;
  for (Component* c : t.components)
    for (const Link& l : c->links()) {
      const int tree = forest.trees.find(t.node(l.a));
      if (l.kind == Link::Kind::kSource) sources[tree].emplace_back(c, t.node(l.a));
      if (l.kind == Link::Kind::kPotentialRoot) candidates[tree].push_back(c);
    }
  std::map<int, std::vector<std::string>> tree_members;  // a component in every tree it touches
  for (Component* c : t.components) {
    std::set<int> trees;
    for (const Frame* f : c->frames()) trees.insert(forest.trees.find(t.node(f)));
    for (int tree : trees) tree_members[tree].push_back(c->name());
  }
  for (const auto& [tree, members] : tree_members) {
    const auto& src = sources[tree];
    if (src.size() > 1) {
      auto members_path = forest.path(src[0].second, src[1].second);
      members_path.insert(members_path.begin(), src[0].first);
      members_path.push_back(src[1].first);
      throw_loop(members_path, *t.frames[t.node_frames[src[1].second][0]]);
    }
    if (src.size() == 1) {
      report.trees.push_back("held by " + src[0].first->name() + ": " + join(members, ", "));
      continue;
    }
    const auto& cand = candidates[tree];
    if (cand.empty())
      throw ModelError(join(members, ", ") +
                       ": not connected to World or Fixed, and none of these components can move "
                       "freely (a RigidBody can); connect them to the ground or add a body");
    // the root carries the tree's rigid motion: the body given a start state, else the first
    std::vector<const Component*> started;
    for (const Component* c : cand)
      if (c->has_root_start()) started.push_back(c);
    if (started.size() > 1)
      throw ModelError(started[0]->name() + ", " + started[1]->name() +
                       ": both give a start state, but only one body of a free tree carries the "
                       "rigid motion (the others follow through their joints); give it for one");
    const Component* root = started.empty() ? cand.front() : started.front();
    roots.insert(root);
    report.roots.push_back(root->name());
    report.trees.push_back("free, root " + root->name() + ": " + join(members, ", "));
  }

  return roots;
}

void Assembler::index(const Topology& t, Dae& dae) {
  StructureReport& report = dae.report_;
  std::vector<int> node_base(t.n_nodes(), -1);
  auto add_var = [&](std::string name, double start, bool differential) {
    dae.var_names_.push_back(std::move(name));
    dae.start_.push_back(start);
    dae.differential_.push_back(differential);
    return static_cast<int>(dae.var_names_.size()) - 1;
  };
  std::vector<int> first_flow(t.frames.size());
  for (Component* c : t.components) {
    Dae::Slot slot;
    slot.component = c;
    slot.global.resize(c->n_local());
    slot.differential.assign(c->n_local(), false);
    for (const Frame* f : c->frames()) {
      const int n = t.node(f);
      if (node_base[n] < 0) {
        const auto names = potential_names(f->path());
        for (int j = 0; j < FrameLayout::potentials; ++j) {
          const bool diagonal = j >= FrameLayout::T && j < FrameLayout::v_0 && (j - 3) % 4 == 0;
          const int v = add_var(names[j], diagonal ? 1.0 : 0.0, false);
          if (j == 0) node_base[n] = v;
        }
      }
      for (int j = 0; j < FrameLayout::potentials; ++j)
        slot.global[f->local() + j] = node_base[n] + j;
      for (int j = 0; j < FrameLayout::flows; ++j) {
        const std::string name =
            f->path() + (j < 3 ? ".f[" : ".t[") + std::to_string(j % 3 + 1) + "]";
        slot.global[f->local() + FrameLayout::f + j] = add_var(name, 0.0, false);
      }
      first_flow[t.frame_id.at(f)] = slot.global[f->local() + FrameLayout::f];
    }
    const int n_frame_vars = static_cast<int>(c->frames().size()) * FrameLayout::size;
    for (int k = 0; k < c->n_internal(); ++k) {
      const VarSpec& v = c->variables()[k];
      slot.global[n_frame_vars + k] = add_var(c->name() + "." + v.name, v.start, v.differential);
      slot.differential[n_frame_vars + k] = v.differential;
    }
    slot.eq_offset = static_cast<int>(dae.eq_names_.size());
    for (int i = 0; i < c->n_equations(); ++i) {
      dae.eq_names_.push_back(c->name() + "." + c->equation_name(i));
      dae.eq_owner_.push_back(c);
    }
    for (const EqBlock& b : c->equation_blocks()) {
      (b.kind == EqKind::kKinematic ? report.n_kinematic
       : b.kind == EqKind::kFlow    ? report.n_flow
                                    : report.n_internal) += b.count;
    }
    dae.max_local_ = std::max(dae.max_local_, c->n_local());
    dae.max_eq_ = std::max(dae.max_eq_, c->n_equations());
    dae.max_scratch_ = dae.max_scratch_.max(c->scratch_size());
    c->breakpoints(dae.breakpoints_);
    dae.slots_.push_back(std::move(slot));
  }
  for (int n = 0; n < t.n_nodes(); ++n) {
    Dae::ConnectionSum sum;
    sum.eq_offset = static_cast<int>(dae.eq_names_.size());
    std::vector<std::string> paths;
    for (int fi : t.node_frames[n]) {
      sum.flows.push_back(first_flow[fi]);
      paths.push_back(t.frames[fi]->path());
    }
    const std::string set = "connect(" + join(paths, ",") + ")";
    for (int k = 0; k < 6; ++k) {
      dae.eq_names_.push_back(set + (k < 3 ? ".sum_f[" : ".sum_t[") + std::to_string(k % 3 + 1) +
                              "]");
      dae.eq_owner_.push_back(&t.frames[t.node_frames[n][0]]->owner());
    }
    report.n_connection += 6;
    dae.sums_.push_back(std::move(sum));
  }
  std::sort(dae.breakpoints_.begin(), dae.breakpoints_.end());
  dae.breakpoints_.erase(std::unique(dae.breakpoints_.begin(), dae.breakpoints_.end()),
                         dae.breakpoints_.end());
  const int n_var = static_cast<int>(dae.var_names_.size());
  const int n_eq = static_cast<int>(dae.eq_names_.size());
  dae.n_ = n_var;
  report.n_unknowns = n_var;
  report.n_equations = n_eq;
  for (int v = 0; v < n_var; ++v)
    if (dae.differential_[v]) report.states.push_back(dae.var_names_[v]);
}

graph::Incidence Assembler::pattern(Dae& dae) {
  const int n_var = dae.n_, n_eq = static_cast<int>(dae.eq_names_.size());
  graph::Incidence incidence;
  incidence.n_equations = n_eq;
  incidence.n_variables = n_var;
  incidence.differential = dae.differential_;
  incidence.equations.resize(n_eq);
  for (Dae::Slot& slot : dae.slots_) {
    const Component& c = *slot.component;
    const int n = c.n_local(), m = c.n_equations();
    // one evaluation on a tape whose leaf j is y_j and leaf n + j is y'_j
    DepTape tape(2 * n);
    std::vector<Dep> y(n), yp(n), r(m, Dep(0.0));
    for (int j = 0; j < n; ++j) {
      y[j] = Dep(dae.start_[slot.global[j]], TapeTangent{&tape, j});
      yp[j] = Dep(0.0, TapeTangent{&tape, n + j});
    }
    ComponentScratch<Dep> scratch(c);
    Eval<Dep> x(y.data(), yp.data(), 0.0, scratch.get());
    Residual<Dep> res(r.data());
    c.residual(x, res);
    // A derivative the component did not declare differential is an error. Of several, name
    // the first in the order (j / 64, i, j) in which the earlier pattern stage, which seeded 64
    // variables at a time, met them: the message does not depend on how the pattern is found.
    struct Misuse {
      int chunk, eq, var;
      bool operator<(const Misuse& o) const {
        return std::tie(chunk, eq, var) < std::tie(o.chunk, o.eq, o.var);
      }
    };
    bool misused = false;
    Misuse first_misuse{};
    std::vector<int> leaves;
    int no_entry = -1;  // first equation that depends on no variable
    for (int i = 0; i < m; ++i) {
      leaves.clear();
      tape.leaves(r[i].t.node, leaves);  // sorted: the y_j first, then the y'_j
      const auto split = std::lower_bound(leaves.begin(), leaves.end(), n);
      for (auto it = split; it != leaves.end(); ++it) {
        const int j = *it - n;
        const Misuse here{j / 64, i, j};
        if (!slot.differential[j] && (!misused || here < first_misuse)) {
          misused = true;
          first_misuse = here;
        }
      }
      if (leaves.empty() && no_entry < 0) no_entry = i;
      // merge the two sorted runs: (local eq i, local var j) and whether it uses y'_j
      auto a = leaves.begin(), b = split;
      while (a != split || b != leaves.end()) {
        const int j = (b == leaves.end() || (a != split && *a <= *b - n)) ? *a : *b - n;
        const bool on_y = a != split && *a == j;
        const bool on_derivative = b != leaves.end() && *b - n == j;
        if (on_y) ++a;
        if (on_derivative) ++b;
        incidence.equations[slot.eq_offset + i].push_back({slot.global[j], on_derivative});
        slot.jac.push_back({i, j, -1, -1});
      }
    }
    if (misused)
      throw ModelError(c.name() + "." + c.equation_name(first_misuse.eq) +
                       ": uses the derivative of " + c.name() + "." +
                       c.local_name(first_misuse.var) +
                       ", which the component did not declare differential");
    if (no_entry >= 0)
      throw ModelError(c.name() + "." + c.equation_name(no_entry) +
                       ": the equation depends on no variable");
  }
  for (const Dae::ConnectionSum& sum : dae.sums_)
    for (int k = 0; k < 6; ++k)
      for (int first : sum.flows)
        incidence.equations[sum.eq_offset + k].push_back({first + k, false});

  return incidence;
}

graph::IndexAnalysis Assembler::check_structure(const graph::Incidence& incidence, Dae& dae) {
  const int n_var = dae.n_, n_eq = static_cast<int>(dae.eq_names_.size());
  StructureReport& report = dae.report_;
  const std::string& model_name = report.model_name;
  std::vector<bool> derivative_used(n_var, false);
  for (const auto& eq : incidence.equations)
    for (const auto& e : eq)
      if (e.on_derivative) derivative_used[e.variable] = true;
  for (int v = 0; v < n_var; ++v)
    if (dae.differential_[v] && !derivative_used[v])
      throw ModelError(dae.var_names_[v] +
                       ": declared differential, but no equation uses its derivative");
  const graph::IndexAnalysis analysis = graph::analyse_index(incidence);
  if (analysis.singular) {
    std::vector<std::string> over, under;
    std::set<std::string> involved;
    for (int e : analysis.overdetermined_equations) {
      over.push_back(dae.eq_names_[e]);
      involved.insert(dae.eq_owner_[e]->name());
    }
    for (int v : analysis.underdetermined_variables) {
      under.push_back(dae.var_names_[v]);
      involved.insert(dae.var_names_[v].substr(0, dae.var_names_[v].find('.')));
    }
    std::ostringstream s;
    s << model_name << ": structurally singular: " << n_eq << " equations for " << n_var
      << " unknowns; components involved: "
      << join(std::vector<std::string>(involved.begin(), involved.end()), ", ");
    if (!over.empty()) s << "\n  over-determined equations: " << join(over, ", ", 12);
    if (!under.empty()) s << "\n  undetermined variables: " << join(under, ", ", 12);
    throw ModelError(s.str());
  }
  report.index = analysis.index;
  if (analysis.index > 1 || analysis.index < 0) {
    std::vector<std::string> diff;
    std::set<std::string> involved;
    for (int e = 0; e < n_eq; ++e)
      if (analysis.differentiations[e] > 0) {
        diff.push_back(dae.eq_names_[e]);
        involved.insert(dae.eq_owner_[e]->name());
      }
    throw ModelError(
        model_name + ": structural index " +
        (analysis.index < 0 ? std::string(">10") : std::to_string(analysis.index)) +
        "; components involved: " +
        join(std::vector<std::string>(involved.begin(), involved.end()), ", ") +
        "; these equations would need differentiating: " + join(diff, ", ", 12) +
        ". flexframe solves index-1 systems: a joint needs inertia (a body) on one of its sides, "
        "and a component must state its kinematics at velocity and acceleration level too");
  }
  for (const auto& b : analysis.blocks) report.block_sizes.push_back(static_cast<int>(b.size()));
  return analysis;
}

void Assembler::classify(const graph::Incidence& incidence, const graph::IndexAnalysis& analysis,
                         Dae& dae) {
  const int n_var = dae.n_;
  // derivative level: a block whose equations use some y' (a state's derivative, an unknown of
  // the index-1 system) or an unknown of a derivative-level block; blocks come in solve order
  dae.derivative_level_.assign(n_var, false);
  for (const auto& block : analysis.blocks) {
    bool level = false;
    for (int e : block)
      for (const auto& entry : incidence.equations[e])
        level = level || entry.on_derivative ||
                (!dae.differential_[entry.variable] && dae.derivative_level_[entry.variable]);
    if (!level) continue;
    for (int e : block) {
      const int v = analysis.matching.row_to_col[e];
      if (!dae.differential_[v]) dae.derivative_level_[v] = true;
    }
  }
}

namespace {

/// The values of the unknowns a time-invariant component fixes alone: fixed_by[i] is the local
/// variable that local equation i alone determines, or -1. Newton on those equations together
/// (each reads one variable, so the Jacobian is diagonal), from the start values; an equation
/// that does not converge to the rounding level leaves fixed_by[i] = -1 (its unknown stays).
std::vector<double> solve_fixed_unknowns(const Component& c, const std::vector<double>& start,
                                         std::vector<int>& fixed_by) {
  const int n = c.n_local(), m = c.n_equations();
  std::vector<double> x(start);
  std::vector<Dual> y(n), yp(n, Dual(0.0)), r(m);
  ComponentScratch<Dual> scratch(c);
  std::vector<bool> converged(m, false);
  for (int iteration = 0; iteration < 8; ++iteration) {
    for (int j = 0; j < n; ++j) y[j] = Dual(x[j]);
    for (int i = 0; i < m; ++i)
      if (fixed_by[i] >= 0) y[fixed_by[i]].t.d[0] = 1.0;
    Eval<Dual> ev(y.data(), yp.data(), 0.0, scratch.get());
    Residual<Dual> res(r.data());
    for (int i = 0; i < m; ++i) r[i] = Dual(0.0);
    c.residual(ev, res);
    bool all = true;
    for (int i = 0; i < m; ++i) {
      const int j = fixed_by[i];
      if (j < 0) continue;
      // the rounding level of an equation like r_0 − r = 0, with margin
      converged[i] = std::abs(r[i].v) <= 1e-15 * (1.0 + std::abs(x[j]));
      if (converged[i]) continue;
      all = false;
      if (r[i].t.d[0] != 0.0 && std::isfinite(r[i].t.d[0])) x[j] -= r[i].v / r[i].t.d[0];
    }
    if (all) break;
  }
  for (int i = 0; i < m; ++i)
    if (!converged[i]) fixed_by[i] = -1;
  return x;
}

}  // namespace

graph::Incidence Assembler::reduce(const graph::Incidence& incidence, bool enabled, Dae& dae) {
  const int n_full = dae.n_, n_eq_full = static_cast<int>(dae.eq_names_.size());
  enum class Fate { kept, constant, alias };
  std::vector<Fate> fate(n_full, Fate::kept);
  std::vector<double> value(n_full, 0.0);
  std::vector<int> representative(n_full, -1);
  std::vector<bool> removed(n_eq_full, false);
  StructureReport::Reduction& report = dae.report_.reduction;
  report = {};
  report.enabled = enabled;
  std::vector<bool> is_flow(n_full, false);
  for (const Dae::ConnectionSum& sum : dae.sums_)
    for (int first : sum.flows)
      for (int k = 0; k < 6; ++k) is_flow[first + k] = true;
  if (enabled) {
    // constants: an equation of a time-invariant component that reads one unknown, not its
    // derivative, fixes it for the whole run (World's and Fixed's r_0 = r, T = T0, v_0 = 0, …).
    // Potentials only: a flow belongs to its node's sum, which the pass below reduces.
    for (const Dae::Slot& slot : dae.slots_) {
      const Component& c = *slot.component;
      if (!c.time_invariant()) continue;
      std::vector<int> fixed_by(c.n_equations(), -1);
      for (int i = 0; i < c.n_equations(); ++i) {
        const auto& row = incidence.equations[slot.eq_offset + i];
        if (row.size() != 1 || row[0].on_derivative || dae.differential_[row[0].variable] ||
            is_flow[row[0].variable])
          continue;
        for (int j = 0; j < c.n_local() && fixed_by[i] < 0; ++j)
          if (slot.global[j] == row[0].variable) fixed_by[i] = j;
      }
      std::vector<double> start(c.n_local());
      for (int j = 0; j < c.n_local(); ++j) start[j] = dae.start_[slot.global[j]];
      const std::vector<double> x = solve_fixed_unknowns(c, start, fixed_by);
      for (int i = 0; i < c.n_equations(); ++i) {
        if (fixed_by[i] < 0) continue;
        const int v = slot.global[fixed_by[i]];
        if (fate[v] != Fate::kept) continue;
        fate[v] = Fate::constant;
        value[v] = x[fixed_by[i]];
        removed[slot.eq_offset + i] = true;
        ++report.constants;
      }
    }
    // nodes of one frame: its flows are zero; of two frames: f_b = −f_a, the later variable an
    // alias of the earlier (canonical order, so a Reversed model reduces alike)
    for (const Dae::ConnectionSum& sum : dae.sums_) {
      if (sum.flows.size() > 2) continue;
      for (int k = 0; k < 6; ++k) removed[sum.eq_offset + k] = true;
      const int a = *std::min_element(sum.flows.begin(), sum.flows.end());
      const int b = *std::max_element(sum.flows.begin(), sum.flows.end());
      for (int k = 0; k < 6; ++k) {
        if (sum.flows.size() == 1) {
          fate[a + k] = Fate::constant;
          ++report.constants;
        } else {
          fate[b + k] = Fate::alias;
          representative[b + k] = a + k;
          ++report.aliases;
        }
      }
    }
  }

  // the solver's numbering: kept unknowns and equations in their full order
  std::vector<int> col(n_full, -1), row(n_eq_full, -1);
  dae.kept_.clear();
  for (int v = 0; v < n_full; ++v)
    if (fate[v] == Fate::kept) {
      col[v] = static_cast<int>(dae.kept_.size());
      dae.kept_.push_back(v);
    }
  int n_eq = 0;
  for (int e = 0; e < n_eq_full; ++e)
    if (!removed[e]) row[e] = n_eq++;
  const int n = static_cast<int>(dae.kept_.size());
  if (n != n_eq)
    throw std::logic_error("Assembler::reduce: " + std::to_string(n) + " unknowns left for " +
                           std::to_string(n_eq) + " equations");
  dae.subst_.assign(n_full, {});
  for (int v = 0; v < n_full; ++v) {
    if (fate[v] == Fate::kept) dae.subst_[v] = {col[v], 1.0, 0.0};
    if (fate[v] == Fate::constant) dae.subst_[v] = {-1, 1.0, value[v]};
    if (fate[v] == Fate::alias) dae.subst_[v] = {col[representative[v]], -1.0, 0.0};
  }

  dae.full_names_ = dae.var_names_;
  auto keep = [&](auto& full, const std::vector<int>& index, int count) {
    std::remove_reference_t<decltype(full)> reduced;
    reduced.reserve(count);
    for (std::size_t k = 0; k < index.size(); ++k)
      if (index[k] >= 0) reduced.push_back(full[k]);
    full.swap(reduced);
  };
  keep(dae.var_names_, col, n);
  keep(dae.start_, col, n);
  keep(dae.differential_, col, n);
  keep(dae.derivative_level_, col, n);

  graph::Incidence reduced;
  reduced.n_variables = n;
  reduced.n_equations = n_eq;
  reduced.differential = dae.differential_;
  reduced.equations.resize(n_eq);
  for (int e = 0; e < n_eq_full; ++e) {
    if (row[e] < 0) continue;
    for (const auto& entry : incidence.equations[e]) {
      const Dae::Substitution& sub = dae.subst_[entry.variable];
      if (sub.col >= 0) reduced.equations[row[e]].push_back({sub.col, entry.on_derivative});
    }
  }
  keep(dae.eq_names_, row, n_eq);
  keep(dae.eq_owner_, row, n_eq);

  for (Dae::Slot& slot : dae.slots_) {
    const int m = slot.component->n_equations();
    slot.gather.resize(slot.global.size());
    for (std::size_t j = 0; j < slot.global.size(); ++j)
      slot.gather[j] = dae.subst_[slot.global[j]];
    slot.row.resize(m);
    bool all_kept = true;
    for (int i = 0; i < m; ++i) {
      slot.row[i] = row[slot.eq_offset + i];
      all_kept = all_kept && slot.row[i] >= 0;
    }
    std::vector<Dae::JacEntry> entries;
    for (const Dae::JacEntry& e : slot.jac)
      if (slot.row[e.local_eq] >= 0 && slot.gather[e.local_var].col >= 0) entries.push_back(e);
    slot.jac.swap(entries);
    slot.eq_offset = !all_kept ? -1 : m > 0 ? slot.row[0] : 0;
    slot.active = std::any_of(slot.row.begin(), slot.row.end(), [](int r) { return r >= 0; });
  }
  std::vector<Dae::ConnectionSum> sums;
  for (Dae::ConnectionSum& sum : dae.sums_) {
    if (row[sum.eq_offset] < 0) continue;
    sum.eq_offset = row[sum.eq_offset];
    for (int& first : sum.flows) {
      for (int k = 0; k < 6; ++k)  // the residual reads a frame's 6 flows as one run
        if (col[first + k] != col[first] + k || col[first] < 0)
          throw std::logic_error("Assembler::reduce: a kept connection sum lost a flow");
      first = col[first];
    }
    sums.push_back(std::move(sum));
  }
  dae.sums_.swap(sums);
  dae.n_ = n;
  report.unknowns = n;
  report.equations = n_eq;
  return reduced;
}

void Assembler::scatter(const graph::Incidence& incidence, Dae& dae) {
  const int n_var = dae.n_, n_eq = static_cast<int>(dae.eq_names_.size());
  StructureReport& report = dae.report_;
  std::vector<std::vector<int>> rows_of(n_var);
  for (int e = 0; e < n_eq; ++e)
    for (const auto& entry : incidence.equations[e]) rows_of[entry.variable].push_back(e);
  dae.col_start_.assign(n_var + 1, 0);
  dae.leaf_.assign(n_var, false);
  for (int v = 0; v < n_var; ++v) {
    auto& rows = rows_of[v];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    dae.leaf_[v] = !dae.differential_[v] && rows.size() == 1;
    dae.col_start_[v + 1] = dae.col_start_[v] + static_cast<int>(rows.size());
    dae.row_index_.insert(dae.row_index_.end(), rows.begin(), rows.end());
  }
  auto position = [&](int row, int col) {
    auto first = dae.row_index_.begin() + dae.col_start_[col];
    auto last = dae.row_index_.begin() + dae.col_start_[col + 1];
    return static_cast<int>(std::lower_bound(first, last, row) - dae.row_index_.begin());
  };
  for (Dae::Slot& slot : dae.slots_) {
    for (auto& e : slot.jac) {
      const Dae::Substitution& g = slot.gather[e.local_var];
      e.pos = position(slot.row[e.local_eq], g.col);
      e.scale = g.scale;
    }
    split_dense_rows(slot);
    colour_columns(slot);
    dae.max_dense_ = std::max(dae.max_dense_,
                              static_cast<std::size_t>(slot.n_dense) * slot.component->n_local());
    report.jacobian_passes += (slot.n_colors + kChunk - 1) / kChunk;
    report.dense_rows += slot.n_dense;
  }
  for (Dae::ConnectionSum& sum : dae.sums_)
    for (int k = 0; k < 6; ++k)
      for (int first : sum.flows) sum.pos.push_back(position(sum.eq_offset + k, first + k));
}

void Assembler::outputs(const Model& model, Dae& dae) {
  std::map<const Component*, const Dae::Slot*> slot_of;
  for (const Dae::Slot& slot : dae.slots_) slot_of[slot.component] = &slot;
  for (const auto& owned : model.components()) {  // declaration order
    const Dae::Slot& slot = *slot_of.at(owned.get());
    const Component& c = *owned;
    for (int j = 0; j < c.n_local(); ++j) {
      dae.output_names_.push_back(c.name() + "." + c.local_name(j));
      dae.output_vars_.push_back(slot.global[j]);
    }
  }
  for (std::size_t k = 0; k < dae.output_names_.size(); ++k)
    dae.aliases_.emplace_back(dae.output_names_[k], dae.output_vars_[k]);
  std::sort(dae.aliases_.begin(), dae.aliases_.end());
}

}  // namespace flexframe
