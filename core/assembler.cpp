#include "flexframe/core/assembler.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "assembler_internal.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/graph.hpp"
#include "flexframe/core/loop_cut.hpp"
#include "flexframe/core/text.hpp"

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

Dae Assembler::run(Model& model, const std::string& model_name, const AssembleOptions& options) {
  Dae dae;
  dae.model_components_ = model.share_components();
  dae.report_.model_name = model_name;
  Topology t = topology(model, dae.report_);
  const std::set<const Component*> roots = spanning_forest(t, dae.report_);
  mark_flow_rate_nodes(t, roots);
  for (Component* c : t.components) {  // declare
    std::vector<bool> rate_frames;
    for (const Frame* f : c->frames()) rate_frames.push_back(t.rates_at(t.node(f)));
    c->prepare(roots.count(c) > 0, t.gravity, rate_frames);
  }
  for (const Component* c : t.components) c->describe(dae.report_.notes);
  const LoopPlan plan = close_loops(t, dae);
  index(t, plan, dae);
  const graph::Incidence incidence = pattern(dae);
  const graph::IndexAnalysis analysis = check_structure(incidence, dae);
  if (!dae.owned_.empty()) report_unreduced_index(incidence, dae);
  classify(incidence, analysis, dae);
  scatter(reduce(incidence, analysis, options.reduce, dae), dae);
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
        " not connected; connect it (only the frames of World, bodies and beams may stay open)");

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

std::set<const Component*> Assembler::spanning_forest(Topology& t, StructureReport& report) {
  std::set<const Component*> roots;
  // Kruskal over the nodes and the ground (node n_nodes: a source is a link from it), links in
  // the order in which they are least wanted as a cut: sources, bodies, rigid connections, then
  // joints, each group in canonical order. A link whose ends are already in one tree closes a
  // loop and becomes its cut, so a loop is cut at its last joint, else at its last rigid
  // connection, else at a body (two clamps on one beam: the beam's frame_b).
  const int ground = t.n_nodes();
  Forest forest(t.n_nodes() + 1);
  UnionFind groups(t.n_nodes());  // the trees without the ground: what the report lists
  struct Ordered {
    int rank, order;  // order: canonical, the tie-break (std::sort, not stable_sort: its
    Component* c;     // temporary buffer is a nothrow new, which tests that count
    const Link* l;    // allocations by replacing operator new do not pair with their delete)
  };
  std::vector<Ordered> links;
  for (Component* c : t.components)
    for (const Link& l : c->links()) {
      if (l.kind == Link::Kind::kPotentialRoot) continue;
      const int rank =
          l.kind == Link::Kind::kSource ? 0 : 3 - static_cast<int>(c->cut_preference());
      links.push_back({rank, static_cast<int>(links.size()), c, &l});
    }
  std::sort(links.begin(), links.end(), [](const Ordered& a, const Ordered& b) {
    return a.rank != b.rank ? a.rank < b.rank : a.order < b.order;
  });
  for (const Ordered& o : links) {
    const bool source = o.l->kind == Link::Kind::kSource;
    const Frame* moved = source ? o.l->a : o.l->b;
    const int na = source ? ground : t.node(o.l->a), nb = t.node(moved);
    if (forest.trees.find(na) == forest.trees.find(nb)) {
      LoopCutSite cut;
      cut.component = o.c;
      cut.frame = moved;
      cut.tree_node = nb;
      cut.loop = forest.path(na, nb);
      cut.loop.push_back(o.c);
      t.cuts.push_back(std::move(cut));
      continue;
    }
    forest.trees.unite(na, nb);
    forest.adjacency[na].emplace_back(nb, o.c);
    forest.adjacency[nb].emplace_back(na, o.c);
    if (!source) groups.unite(na, nb);
  }
  std::map<int, std::vector<const Component*>> sources, candidates;
  for (Component* c : t.components)
    for (const Link& l : c->links()) {
      const int group = groups.find(t.node(l.a));
      if (l.kind == Link::Kind::kSource) sources[group].push_back(c);
      if (l.kind == Link::Kind::kPotentialRoot) candidates[group].push_back(c);
    }
  std::map<int, std::vector<std::string>> group_members;  // a component in every group it touches
  for (Component* c : t.components) {
    std::set<int> touched;
    for (const Frame* f : c->frames()) touched.insert(groups.find(t.node(f)));
    for (int group : touched) group_members[group].push_back(c->name());
  }
  for (const auto& [group, members] : group_members) {
    const auto& src = sources[group];
    if (!src.empty()) {
      std::vector<std::string> names;
      for (const Component* c : src) names.push_back(c->name());
      report.trees.push_back("held by " + join(names, ", ") + ": " + join(members, ", "));
      continue;
    }
    const auto& cand = candidates[group];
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
    // not a massless body when there is another: its rigid motion would have no inertia, and it
    // could not take the massless form (a root is not asked for flow rates)
    const auto massive =
        std::find_if(cand.begin(), cand.end(), [](const Component* c) { return !c->massless(); });
    const Component* first = massive != cand.end() ? *massive : cand.front();
    const Component* root = started.empty() ? first : started.front();
    roots.insert(root);
    report.roots.push_back(root->name());
    report.trees.push_back("free, root " + root->name() + ": " + join(members, ", "));
  }

  return roots;
}

void Assembler::Topology::move_frame(const Frame* f, int n) {
  const int id = frame_id.at(f);
  auto& old = node_frames[node_of[id]];
  old.erase(std::find(old.begin(), old.end(), id));
  if (n == n_nodes()) node_frames.emplace_back();
  node_of[id] = n;
  node_frames[n].push_back(id);
}

void Assembler::Topology::add_component(Component* c, const std::vector<int>& nodes) {
  components.push_back(c);
  for (std::size_t k = 0; k < c->frames().size(); ++k) {
    const Frame* f = c->frames()[k];
    const int id = static_cast<int>(frames.size());
    frame_id[f] = id;
    frames.push_back(f);
    node_of.push_back(nodes[k]);
    node_frames[nodes[k]].push_back(id);
  }
}

void Assembler::mark_flow_rate_nodes(Topology& t, const std::set<const Component*>& roots) {
  t.rate_node.assign(t.n_nodes(), false);
  // A massless body takes the massless form when beyond one of its ends there are only loads
  // and massless bodies in that form (a chain of StiffBeams ending in a load): grown from the
  // loaded ends inwards until nothing changes. free_end: the node where the rest lies.
  std::map<const Component*, int> free_end;
  for (bool changed = true; changed;) {
    changed = false;
    for (const Component* c : t.components) {
      if (!c->massless() || roots.count(c) > 0 || free_end.count(c) > 0) continue;
      std::vector<int> free_nodes;
      for (const Frame* f : c->frames()) {
        const int n = t.node(f);
        bool free = true;
        for (int fi : t.node_frames[n]) {
          const Component& other = t.frames[fi]->owner();
          if (&other == c || (other.states_flow_rates() && other.frames().size() == 1)) continue;
          const auto it = free_end.find(&other);  // a massless body held through this node
          if (it == free_end.end() || it->second == n) free = false;
        }
        if (free) free_nodes.push_back(n);
      }
      // both ends free: nothing holds the body (the structure check says so)
      if (free_nodes.size() != 1) continue;
      free_end[c] = free_nodes[0];
      changed = true;
    }
  }
  for (const auto& [c, n] : free_end) t.rate_node[n] = true;
}

void Assembler::index(const Topology& t, const LoopPlan& plan, Dae& dae) {
  StructureReport& report = dae.report_;
  std::vector<int> node_base(t.n_nodes(), -1);
  auto add_var = [&](std::string name, double start, bool differential) {
    dae.var_names_.push_back(std::move(name));
    dae.start_.push_back(start);
    dae.differential_.push_back(differential);
    return static_cast<int>(dae.var_names_.size()) - 1;
  };
  std::vector<int> first_flow(t.frames.size()), first_rate(t.frames.size(), -1);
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
    // a loop coordinate the loop closing made dependent is algebraic, started on the closed
    // configuration, and its y' is a dummy derivative, an algebraic unknown after the internals
    const auto dependent = plan.dependent.find(c);
    auto is_dependent = [&](int k) {
      return dependent != plan.dependent.end() && dependent->second.count(k) > 0;
    };
    for (int k = 0; k < c->n_internal(); ++k) {
      const VarSpec& v = c->variables()[k];
      const bool differential = v.differential && !is_dependent(k);
      const double start = is_dependent(k) ? dependent->second.at(k) : v.start;
      slot.global[n_frame_vars + k] = add_var(variable_name(c->name(), v), start, differential);
      slot.differential[n_frame_vars + k] = differential;
    }
    if (dependent != plan.dependent.end())
      for (const auto& [k, start] : dependent->second) {
        slot.global.push_back(
            add_var("der(" + c->name() + "." + c->variables()[k].name + ")", 0.0, false));
        slot.differential.push_back(false);
        slot.dummy_target.push_back(n_frame_vars + k);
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
    for (const Frame* f : c->frames()) {
      if (!t.rates_at(t.node(f))) continue;
      const int l = c->flow_rate_local(*f);
      if (l < 0)  // mark_flow_rate_nodes asks only components that can
        throw std::logic_error(f->path() + ": the flow rates asked for were not declared");
      first_rate[t.frame_id.at(f)] = slot.global[l];
    }
    dae.max_local_ = std::max(dae.max_local_, static_cast<int>(slot.global.size()));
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
    if (!t.rates_at(n)) continue;
    // the rates of Σf = 0, Σt = 0 at a massless body's loaded end: the cut flows are resolved in
    // the node's one frame, so their components' rates sum to zero as well
    for (int order = 1; order <= 2; ++order) {
      Dae::ConnectionSum rates;
      rates.eq_offset = static_cast<int>(dae.eq_names_.size());
      for (int fi : t.node_frames[n]) rates.flows.push_back(first_rate[fi] + 6 * (order - 1));
      for (int k = 0; k < 6; ++k) {
        const std::string row =
            std::string(k < 3 ? "sum_f[" : "sum_t[") + std::to_string(k % 3 + 1) + "]";
        dae.eq_names_.push_back(order == 1 ? "der(" + set + "." + row + ")"
                                           : "der(der(" + set + "." + row + "))");
        dae.eq_owner_.push_back(&t.frames[t.node_frames[n][0]]->owner());
      }
      report.n_connection += 6;
      dae.sums_.push_back(std::move(rates));
    }
  }
  std::sort(dae.breakpoints_.begin(), dae.breakpoints_.end());
  dae.breakpoints_.erase(std::unique(dae.breakpoints_.begin(), dae.breakpoints_.end()),
                         dae.breakpoints_.end());
  const int n_var = static_cast<int>(dae.var_names_.size());
  const int n_eq = static_cast<int>(dae.eq_names_.size());
  if (!plan.start.empty())  // the poses of the closed loops
    for (int v = 0; v < n_var; ++v) {
      const auto it = plan.start.find(dae.var_names_[v]);
      if (it != plan.start.end()) dae.start_[v] = it->second;
    }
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
    std::vector<int> dummy_of(n, -1);  // local -> its dummy derivative's virtual local
    for (std::size_t k = 0; k < slot.dummy_target.size(); ++k)
      dummy_of[slot.dummy_target[k]] = n + static_cast<int>(k);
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
        if (!slot.differential[j] && dummy_of[j] < 0 && (!misused || here < first_misuse)) {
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
        const int dummy = on_derivative ? dummy_of[j] : -1;  // y'_j is an unknown of its own
        if (dummy < 0 || on_y) {
          incidence.equations[slot.eq_offset + i].push_back(
              {slot.global[j], dummy < 0 && on_derivative});
          slot.jac.push_back({i, j, -1, -1});
        }
        if (dummy >= 0) {
          incidence.equations[slot.eq_offset + i].push_back({slot.global[dummy], false});
          slot.jac.push_back({i, dummy, -1, -1});
        }
      }
    }
    if (misused)
      throw ModelError(c.name() + "." + c.equation_name(first_misuse.eq) +
                       ": uses the derivative of " + c.full_name(first_misuse.var) +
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

void Assembler::report_unreduced_index(const graph::Incidence& incidence, Dae& dae) {
  // The same system without the index reduction: the loop cuts' velocity and acceleration
  // constraints left out, every dummy derivative the y' of its coordinate again. Pantelides'
  // algorithm on it says how often each equation would have to be differentiated: the position
  // constraints twice (index 3), which is what the LoopCuts state.
  std::vector<bool> drop_row(incidence.n_equations, false);
  std::vector<int> derivative_of(incidence.n_variables, -1);  // dummy -> its coordinate
  for (const Dae::Slot& slot : dae.slots_) {
    const Component& c = *slot.component;
    if (dynamic_cast<const LoopCut*>(&c))
      for (const EqBlock& b : c.equation_blocks())
        if (b.level == EqLevel::kVelocity || b.level == EqLevel::kAcceleration)
          for (int i = 0; i < b.count; ++i) drop_row[slot.eq_offset + b.offset + i] = true;
    for (std::size_t k = 0; k < slot.dummy_target.size(); ++k)
      derivative_of[slot.global[c.n_local() + k]] = slot.global[slot.dummy_target[k]];
  }
  std::vector<int> column(incidence.n_variables, -1), row(incidence.n_equations, -1);
  graph::Incidence u;
  for (int v = 0; v < incidence.n_variables; ++v)
    if (derivative_of[v] < 0) column[v] = u.n_variables++;
  u.differential.assign(u.n_variables, false);
  for (int v = 0; v < incidence.n_variables; ++v)
    if (column[v] >= 0) u.differential[column[v]] = incidence.differential[v];
  for (int e = 0; e < incidence.n_equations; ++e) {
    if (drop_row[e]) continue;
    row[e] = u.n_equations++;
    u.equations.emplace_back();
    for (const auto& entry : incidence.equations[e]) {
      const int target = derivative_of[entry.variable];
      if (target >= 0) {
        u.equations.back().push_back({column[target], true});
        u.differential[column[target]] = true;
      } else {
        u.equations.back().push_back({column[entry.variable], entry.on_derivative});
      }
    }
  }
  graph::IndexAnalysis a;
  try {
    a = graph::analyse_index(u);
  } catch (const std::invalid_argument& e) {  // a report line must not stop the assembly
    dae.report_.loops.push_back(std::string("  without the reduction: index not available (") +
                                e.what() + ")");
    return;
  }
  std::vector<std::string> differentiated;
  for (int e = 0; e < incidence.n_equations; ++e)
    if (row[e] >= 0 && a.differentiations[row[e]] > 0)
      differentiated.push_back(dae.eq_names_[e] + " (" +
                               std::to_string(a.differentiations[row[e]]) + "×)");
  dae.report_.loops.push_back(
      "  without the reduction (the position constraints alone, no dummy derivatives): "
      "structural index " +
      (a.singular    ? std::string("undefined (structurally singular)")
       : a.index < 0 ? std::string(">10")
                     : std::to_string(a.index)) +
      (differentiated.empty() ? std::string()
                              : "; Pantelides differentiates " + join(differentiated, ", ", 12)));
}

void Assembler::classify(const graph::Incidence& incidence, const graph::IndexAnalysis& analysis,
                         Dae& dae) {
  const int n_var = dae.n_;
  // derivative level: a block whose equations use some y' (a state's derivative, an unknown of
  // the index-1 system) or an unknown of a derivative-level block; blocks come in solve order.
  // A second flow rate (der(der(f)), Declaration::flow_rates) is at that level too: it stands
  // where a mass would put y', and like an acceleration it is the second derivative of a
  // position-level unknown (the massless form's q̈ and frame_b's a_0 follow from it). A first
  // flow rate is left out of the test like a cut flow, without passing that on (a flow at that
  // level by y', a body's, still passes it on): the massless
  // form's q̇ and frame_b's v_0, w that it gives are velocities, tested. (Tested, a rate that is
  // zero where the load lies in a plane, der(t[1]) of the beam's other end, was held to atol
  // while its rounding is ε·|F|·ω: StiffBeamTipLoad reversed took 1199 steps for 0.5 s, 593
  // Newton failures; the second rates alone took the forward one from 9123 steps to 25.)
  // `natural` is that level by propagation; `untested` holds what is left out of the test
  // without passing it on
  std::vector<bool> natural(n_var, false), untested(n_var, false), second_rate(n_var, false);
  for (const Dae::Slot& slot : dae.slots_) {
    const Component& c = *slot.component;
    const int n_frame_vars = static_cast<int>(c.frames().size()) * FrameLayout::size;
    for (int k = 0; k < c.n_internal(); ++k) {
      const int v = slot.global[n_frame_vars + k];
      if (c.variables()[k].der_order == 2) second_rate[v] = true;
      if (c.variables()[k].der_order == 1) untested[v] = true;
    }
  }
  // so are the cut flows at such a body's ends: they are position-level there (a load gives
  // them, no mass), but like any cut flow their accuracy follows from the poses they determine;
  // tested, a flow that is zero in exact arithmetic was held to atol while its Newton error is
  // |F|·δθ (the clamp's axial f[1] of the reversed StiffBeamTipLoad: 267 steps, 127 failures)
  std::vector<bool> rated_flow(n_var, false);
  for (const Dae::Slot& slot : dae.slots_) {
    const Component& c = *slot.component;
    const bool rated = std::any_of(c.variables().begin(), c.variables().end(),
                                   [](const VarSpec& v) { return v.der_order > 0; });
    if (!rated) continue;
    for (const Frame* f : c.frames()) rated_flow[slot.global[f->local() + FrameLayout::f]] = true;
  }
  for (const Dae::ConnectionSum& sum : dae.sums_) {
    const bool rated = std::any_of(sum.flows.begin(), sum.flows.end(),
                                   [&](int first) { return rated_flow[first]; });
    if (!rated) continue;
    for (int first : sum.flows)
      for (int k = 0; k < FrameLayout::flows; ++k) untested[first + k] = true;
  }
  for (const auto& block : analysis.blocks) {
    bool level = false;
    for (int e : block) level = level || second_rate[analysis.matching.row_to_col[e]];
    for (int e : block)
      for (const auto& entry : incidence.equations[e])
        level = level || entry.on_derivative ||
                (!dae.differential_[entry.variable] && natural[entry.variable]);
    if (!level) continue;
    for (int e : block) {
      const int v = analysis.matching.row_to_col[e];
      if (!dae.differential_[v]) natural[v] = true;
    }
  }
  dae.derivative_level_.assign(n_var, false);
  for (int v = 0; v < n_var; ++v) dae.derivative_level_[v] = natural[v] || untested[v];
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

namespace {

/// Components whose equations may assign: small, and without dense rows, so that evaluating
/// one again for its assignments costs little beside the beams the solver keeps.
bool cheap(const Component& c) {
  constexpr int kMaxLocals = 128;  // four frames and 8 internals
  return c.dense_equations().empty() && c.n_local() <= kMaxLocals;
}

/// A deterministic scatter in [−0.5, 0.5] for background `b`, local `j`.
double scatter_value(int b, int j) {
  std::uint64_t x = static_cast<std::uint64_t>(b) * 0x9E3779B97F4A7C15ull +
                    static_cast<std::uint64_t>(j + 1) * 0xBF58476D1CE4E5B9ull;
  x ^= x >> 31;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 29;
  return static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5;
}

/// For each candidate (local equation i, local variable j) of component c: the coefficient c_i
/// when r_i = c_i·y_j + g(t, the other unknowns) with c_i a constant, else 0. Tested by AD at the
/// start values (t = 0) and at two scattered backgrounds of y and y' of every local (±0.5 at
/// t = 0.37 s, ±5 at t = 2.9 s), with y_j at 0 and at 1.5: the derivative must be the same
/// nonzero number at all six points (to 1e-14 of itself, rounding). A component that throws or
/// gives a non-finite derivative keeps its equations. This is a test, not a proof: a coefficient
/// that changed only outside these points would be taken for constant; today's components'
/// assigning equations are all linear in their unknown with coefficient ±1 or a mass.
std::vector<double> constant_coefficients(const Component& c, const std::vector<double>& start,
                                          const std::vector<bool>& differential,
                                          const std::vector<std::pair<int, int>>& candidates) {
  const int n = c.n_local(), m = c.n_equations();
  const int count = static_cast<int>(candidates.size());
  std::vector<double> coefficient(count, 0.0);
  std::vector<bool> constant(count, true);
  std::vector<Dual> y(n), yp(n), r(m);
  ComponentScratch<Dual> scratch(c);
  for (int first = 0; first < count; first += kChunk) {
    const int last = std::min(count, first + kChunk);
    for (int background = 0; background < 3; ++background)
      for (double at : {0.0, 1.5}) {
        // the start values; then scattered by ±0.5 at t = 0.37 s, and by ±5 at t = 2.9 s
        const double spread = background == 2 ? 10.0 : 1.0;
        const double t = background == 0 ? 0.0 : background == 1 ? 0.37 : 2.9;
        for (int j = 0; j < n; ++j) {
          y[j] = Dual(start[j] + (background > 0 ? spread * scatter_value(background, j) : 0.0));
          yp[j] = Dual(differential[j] && background > 0 ? spread * scatter_value(background + 2, j)
                                                         : 0.0);
        }
        for (int k = first; k < last; ++k) {
          y[candidates[k].second] = Dual(at);
          y[candidates[k].second].t.d[k - first] = 1.0;
        }
        for (int i = 0; i < m; ++i) r[i] = Dual(0.0);
        try {
          Eval<Dual> x(y.data(), yp.data(), t, scratch.get());
          Residual<Dual> res(r.data());
          c.residual(x, res);
        } catch (const std::exception&) {
          return std::vector<double>(count, 0.0);
        }
        for (int k = first; k < last; ++k) {
          const double d = r[candidates[k].first].t.d[k - first];
          if (background == 0 && at == 0.0)
            coefficient[k] = d;
          else if (!(std::abs(d - coefficient[k]) <= 1e-14 * std::abs(coefficient[k])))
            constant[k] = false;
        }
      }
  }
  for (int k = 0; k < count; ++k)
    if (!constant[k] || coefficient[k] == 0.0 || !std::isfinite(coefficient[k]))
      coefficient[k] = 0.0;
  return coefficient;
}

}  // namespace

graph::Incidence Assembler::reduce(const graph::Incidence& incidence,
                                   const graph::IndexAnalysis& analysis, bool enabled, Dae& dae) {
  const int n_full = dae.n_, n_eq_full = static_cast<int>(dae.eq_names_.size());
  enum class Fate { kept, constant, alias, assigned };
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
  // what an unknown of the full system stands for after constants and aliases
  auto effective = [&](int v) { return fate[v] == Fate::alias ? representative[v] : v; };

  // assignments: a size-1 BLT block whose equation gives its algebraic unknown explicitly, with
  // a constant coefficient (a load's cut flows f + T·F(t) = 0, a node's last flow, a power).
  // Equations of cheap components and the sums of nodes of three or more frames; a beam's rows
  // stay with the solver.
  std::vector<int> assigns(n_eq_full, -1);  // equation -> the (effective) unknown it assigns
  std::vector<double> coefficient(n_eq_full, 0.0);
  std::vector<int> slot_of_eq(n_eq_full, -1), first_equation(dae.slots_.size());
  for (std::size_t k = 0; k < dae.slots_.size(); ++k) {
    first_equation[k] = dae.slots_[k].eq_offset;
    for (int i = 0; i < dae.slots_[k].component->n_equations(); ++i)
      slot_of_eq[dae.slots_[k].eq_offset + i] = static_cast<int>(k);
  }
  if (enabled) {
    std::map<int, std::vector<std::pair<int, int>>> candidates;  // slot -> (local eq, local var)
    std::vector<bool> taken(n_full, false);
    for (const auto& block : analysis.blocks) {
      if (block.size() != 1 || removed[block[0]]) continue;
      const int e = block[0];
      const int v = analysis.matching.row_to_col[e];
      const int w = effective(v);
      if (dae.differential_[v] || fate[w] != Fate::kept || taken[w]) continue;
      if (slot_of_eq[e] < 0) {  // a node's sum: the flow is −Σ the others
        taken[w] = true;
        assigns[e] = w;
        coefficient[e] = 1.0;
        continue;
      }
      const Dae::Slot& slot = dae.slots_[slot_of_eq[e]];
      if (!cheap(*slot.component)) continue;
      int local = -1, uses = 0;  // the local variable, which must be the only one mapped to w
      for (std::size_t j = 0; j < slot.global.size(); ++j)
        if (effective(slot.global[j]) == w) {
          ++uses;
          if (slot.global[j] == v) local = static_cast<int>(j);
        }
      // a dummy derivative (a virtual local) stays with the solver: its value is a y'
      if (uses != 1 || local < 0 || local >= slot.component->n_local()) continue;
      taken[w] = true;
      candidates[slot_of_eq[e]].emplace_back(e - slot.eq_offset, local);
    }
    for (auto& [k, list] : candidates) {
      const Dae::Slot& slot = dae.slots_[k];
      std::vector<double> start(slot.global.size());
      for (std::size_t j = 0; j < slot.global.size(); ++j) start[j] = dae.start_[slot.global[j]];
      const std::vector<double> c =
          constant_coefficients(*slot.component, start, slot.differential, list);
      for (std::size_t m = 0; m < list.size(); ++m) {
        if (c[m] == 0.0) continue;
        const int e = slot.eq_offset + list[m].first;
        const int v = slot.global[list[m].second];
        assigns[e] = effective(v);
        // r = c·v = c·(±w): the coefficient on the unknown that is assigned
        coefficient[e] = fate[v] == Fate::alias ? -c[m] : c[m];
      }
    }
  }
  // order: by level (1 + the highest level of an assigned unknown the equation reads), then
  // by equation, so that every assignment reads only earlier ones; BLT order gives the levels
  // An assignment whose value depends on more than kMaxDepends of the solver's unknowns stays
  // with the solver: every row that reads it would read them all (the fill of the
  // elimination), and along a chain of joints the dependence grows with the chain (link k's
  // orientation reads φ_1 … φ_k), which would make the Jacobian O(k²). Kept, it starts a new
  // chain of assignments downstream.
  constexpr std::size_t kMaxDepends = 16;
  std::vector<int> level(n_full, -1);
  std::vector<std::vector<int>> depends(n_full);  // of an assigned unknown: the kept it reads
  std::vector<std::tuple<int, int>> order;        // (level, equation)
  for (const auto& block : analysis.blocks) {
    const int e = block[0];
    if (block.size() != 1 || assigns[e] < 0) continue;
    const int w = assigns[e];
    int l = 0;
    std::vector<int> d;
    for (const auto& entry : incidence.equations[e]) {
      const int u = effective(entry.variable);
      if (u == w || fate[u] == Fate::constant) continue;
      if (level[u] >= 0) {  // an assigned unknown, placed earlier
        l = std::max(l, level[u] + 1);
        d.insert(d.end(), depends[u].begin(), depends[u].end());
      } else {
        d.push_back(u);
      }
    }
    std::sort(d.begin(), d.end());
    d.erase(std::unique(d.begin(), d.end()), d.end());
    if (d.size() > kMaxDepends) {
      assigns[e] = -1;
      continue;
    }
    depends[w].swap(d);
    level[w] = l;
    order.emplace_back(l, e);
  }
  std::sort(order.begin(), order.end());
  const int n_assigned = static_cast<int>(order.size());
  std::vector<int> assigned_id(n_full, -1), assigning_id(n_eq_full, -1);
  for (int a = 0; a < n_assigned; ++a) {
    const int e = std::get<1>(order[a]);
    assigning_id[e] = a;
    assigned_id[assigns[e]] = a;
    fate[assigns[e]] = Fate::assigned;
    removed[e] = true;  // from the solver's equations
  }
  report.assignments = n_assigned;
  dae.n_assigned_ = n_assigned;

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
  // rows and columns of the extended Jacobian: the solver's, then the assignments'
  std::vector<int> ext_row(row);
  for (int e = 0; e < n_eq_full; ++e)
    if (assigning_id[e] >= 0) ext_row[e] = n_eq + assigning_id[e];
  dae.subst_.assign(n_full, {});
  for (int v = 0; v < n_full; ++v) {
    const int w = effective(v);
    const double sign = fate[v] == Fate::alias ? -1.0 : 1.0;
    if (fate[w] == Fate::kept) dae.subst_[v] = {col[w], sign, 0.0, -1};
    if (fate[w] == Fate::constant) dae.subst_[v] = {-1, 1.0, value[w], -1};
    if (fate[w] == Fate::assigned) dae.subst_[v] = {-1, sign, 0.0, assigned_id[w]};
  }
  auto ext_col = [&](int v) {
    const Dae::Substitution& s = dae.subst_[v];
    return s.col >= 0 ? s.col : s.assigned >= 0 ? n + s.assigned : -1;
  };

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

  graph::Incidence extended;
  extended.n_variables = n + n_assigned;
  extended.n_equations = n_eq + n_assigned;
  extended.equations.resize(n_eq + n_assigned);
  for (int e = 0; e < n_eq_full; ++e) {
    if (ext_row[e] < 0) continue;
    for (const auto& entry : incidence.equations[e]) {
      const int c = ext_col(entry.variable);
      if (c >= 0) extended.equations[ext_row[e]].push_back({c, entry.on_derivative});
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
    bool all_solver = true;
    for (int i = 0; i < m; ++i) {
      slot.row[i] = ext_row[slot.eq_offset + i];
      all_solver = all_solver && row[slot.eq_offset + i] >= 0;
    }
    std::vector<Dae::JacEntry> entries;
    for (const Dae::JacEntry& e : slot.jac)
      if (slot.row[e.local_eq] >= 0 && ext_col(slot.global[e.local_var]) >= 0) entries.push_back(e);
    slot.jac.swap(entries);
    slot.eq_offset = !all_solver ? -1 : m > 0 ? slot.row[0] : 0;
    slot.active =
        std::any_of(slot.row.begin(), slot.row.end(), [n_eq](int r) { return r >= 0 && r < n_eq; });
    slot.in_jacobian = std::any_of(slot.row.begin(), slot.row.end(), [](int r) { return r >= 0; });
  }
  dae.sum_rows_.clear();
  std::vector<int> sum_row_of(n_eq_full, -1);
  for (const Dae::ConnectionSum& sum : dae.sums_)
    for (int k = 0; k < 6; ++k) {
      const int e = sum.eq_offset + k;
      if (ext_row[e] < 0) continue;
      Dae::SumRow r;
      r.row = ext_row[e];
      r.assigned = assigning_id[e];
      for (int first : sum.flows) r.terms.push_back(dae.subst_[first + k]);
      sum_row_of[e] = static_cast<int>(dae.sum_rows_.size());
      dae.sum_rows_.push_back(std::move(r));
    }
  dae.groups_.clear();
  for (int a = 0; a < n_assigned; ++a) {
    const int e = std::get<1>(order[a]);
    const int k = slot_of_eq[e];
    if (k < 0) {
      Dae::AssignGroup g;
      g.sum_row = sum_row_of[e];
      dae.groups_.push_back(std::move(g));
      continue;
    }
    const Dae::Slot& slot = dae.slots_[k];
    // one group per component and level: a group reads none of its members
    if (dae.groups_.empty() || dae.groups_.back().slot != k ||
        std::get<0>(order[a - 1]) != std::get<0>(order[a]))
      dae.groups_.push_back({k, -1, {}});
    int local = -1;
    for (std::size_t j = 0; j < slot.global.size(); ++j)
      if (effective(slot.global[j]) == assigns[e]) local = static_cast<int>(j);
    dae.groups_.back().members.push_back({e - first_equation[k], local, a, coefficient[e]});
  }
  dae.n_ = n;
  report.unknowns = n;
  report.equations = n_eq;
  return extended;
}

void Assembler::scatter(const graph::Incidence& extended, Dae& dae) {
  const int n = dae.n_, n_assigned = dae.n_assigned_;
  const int n_ext = n + n_assigned;
  StructureReport& report = dae.report_;
  // the extended pattern by rows, each row's columns sorted and unique
  std::vector<std::vector<int>> cols_of(n_ext);
  for (int r = 0; r < n_ext; ++r) {
    for (const auto& entry : extended.equations[r]) cols_of[r].push_back(entry.variable);
    std::sort(cols_of[r].begin(), cols_of[r].end());
    cols_of[r].erase(std::unique(cols_of[r].begin(), cols_of[r].end()), cols_of[r].end());
  }
  // dv's pattern, in assignment order: an assigned unknown depends on the solver's columns its
  // equation reads and on those of the assigned unknowns it reads, all earlier
  std::vector<std::vector<int>> depends(n_assigned);
  for (int a = 0; a < n_assigned; ++a) {
    std::vector<int>& d = depends[a];
    for (int c : cols_of[n + a]) {
      if (c < n) {
        d.push_back(c);
        continue;
      }
      const int u = c - n;
      if (u == a) continue;
      if (u > a) throw std::logic_error("Assembler::scatter: an assignment reads a later one");
      d.insert(d.end(), depends[u].begin(), depends[u].end());
    }
    std::sort(d.begin(), d.end());
    d.erase(std::unique(d.begin(), d.end()), d.end());
  }
  // the solver's pattern: its rows' own columns and, through each assigned unknown they read,
  // that unknown's columns (the fill of the elimination)
  std::vector<std::vector<int>> rows_of(n);
  for (int r = 0; r < n; ++r) {
    std::vector<int> row;
    for (int c : cols_of[r]) {
      if (c < n)
        row.push_back(c);
      else
        row.insert(row.end(), depends[c - n].begin(), depends[c - n].end());
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    for (int c : row) rows_of[c].push_back(r);  // rows come in order: each column's sorted
  }
  dae.col_start_.assign(n + 1, 0);
  dae.row_index_.clear();
  dae.leaf_.assign(n, false);
  for (int v = 0; v < n; ++v) {
    const auto& rows = rows_of[v];
    dae.leaf_[v] = !dae.differential_[v] && rows.size() == 1;
    dae.col_start_[v + 1] = dae.col_start_[v] + static_cast<int>(rows.size());
    dae.row_index_.insert(dae.row_index_.end(), rows.begin(), rows.end());
  }
  auto position = [&](int row, int col) {
    auto first = dae.row_index_.begin() + dae.col_start_[col];
    auto last = dae.row_index_.begin() + dae.col_start_[col + 1];
    const auto it = std::lower_bound(first, last, row);
    if (it == last || *it != row)
      throw std::logic_error("Assembler::scatter: entry not in pattern");
    return static_cast<int>(it - dae.row_index_.begin());
  };
  // the extended Jacobian's CSC, when there is something to eliminate; else the solver's own
  std::vector<int> ext_start, ext_rows;
  if (n_assigned > 0) {
    std::vector<std::vector<int>> ext_rows_of(n_ext);
    for (int r = 0; r < n_ext; ++r)
      for (int c : cols_of[r]) ext_rows_of[c].push_back(r);
    ext_start.assign(n_ext + 1, 0);
    for (int c = 0; c < n_ext; ++c) {
      ext_start[c + 1] = ext_start[c] + static_cast<int>(ext_rows_of[c].size());
      ext_rows.insert(ext_rows.end(), ext_rows_of[c].begin(), ext_rows_of[c].end());
    }
  }
  auto ext_position = [&](int row, int col) {
    if (n_assigned == 0) return position(row, col);
    auto first = ext_rows.begin() + ext_start[col];
    auto last = ext_rows.begin() + ext_start[col + 1];
    const auto it = std::lower_bound(first, last, row);
    if (it == last || *it != row)
      throw std::logic_error("Assembler::scatter: entry not in the extended pattern");
    return static_cast<int>(it - ext_rows.begin());
  };
  auto ext_col = [&](const Dae::Substitution& g) {
    if (g.col < 0 && g.assigned < 0)
      throw std::logic_error("Assembler::scatter: a Jacobian entry on a constant");
    return g.col >= 0 ? g.col : n + g.assigned;
  };
  for (Dae::Slot& slot : dae.slots_) {
    for (auto& e : slot.jac) {
      const Dae::Substitution& g = slot.gather[e.local_var];
      e.pos = ext_position(slot.row[e.local_eq], ext_col(g));
      e.scale = g.scale;
    }
    split_dense_rows(slot);
    colour_columns(slot);
    dae.max_dense_ = std::max(dae.max_dense_,
                              static_cast<std::size_t>(slot.n_dense) * slot.component->n_local());
    report.jacobian_passes += (slot.n_colors + kChunk - 1) / kChunk;
    report.dense_rows += slot.n_dense;
  }
  for (Dae::SumRow& sum : dae.sum_rows_) {
    sum.pos.clear();
    for (const Dae::Substitution& term : sum.terms)
      sum.pos.push_back(ext_position(sum.row, ext_col(term)));
  }

  // the elimination program: J = A + B·dv with dv = −D⁻¹·C (Dae::eliminate)
  Dae::Elimination& el = dae.elimination_;
  el = {};
  if (n_assigned == 0) return;
  el.n_ext = static_cast<int>(ext_rows.size());
  el.dv_start.assign(n_assigned + 1, 0);
  for (int a = 0; a < n_assigned; ++a)
    el.dv_start[a + 1] = el.dv_start[a] + static_cast<int>(depends[a].size());
  auto dv_index = [&](int a, int c) {  // index in dv of column c of assigned unknown a's row
    const auto it = std::lower_bound(depends[a].begin(), depends[a].end(), c);
    return el.dv_start[a] + static_cast<int>(it - depends[a].begin());
  };
  for (int r = 0; r < n; ++r)
    for (int c : cols_of[r]) {
      if (c < n) {
        el.copy.emplace_back(ext_position(r, c), position(r, c));
        continue;
      }
      const int u = c - n;
      for (std::size_t k = 0; k < depends[u].size(); ++k)
        el.b_ops.push_back(
            {ext_position(r, c), el.dv_start[u] + static_cast<int>(k), position(r, depends[u][k])});
    }
  el.c_start.assign(n_assigned + 1, 0);
  el.d_start.assign(n_assigned + 1, 0);
  el.pivot.assign(n_assigned, -1);
  for (int a = 0; a < n_assigned; ++a) {
    for (int c : cols_of[n + a]) {
      const int p = ext_position(n + a, c);
      if (c < n) {
        el.c_ops.emplace_back(p, dv_index(a, c));
      } else if (c - n == a) {
        el.pivot[a] = p;
      } else {
        const int u = c - n;
        for (std::size_t k = 0; k < depends[u].size(); ++k)
          el.d_ops.push_back({p, el.dv_start[u] + static_cast<int>(k), dv_index(a, depends[u][k])});
      }
    }
    if (el.pivot[a] < 0)
      throw std::logic_error("Assembler::scatter: an assigning equation does not read its unknown");
    el.c_start[a + 1] = static_cast<int>(el.c_ops.size());
    el.d_start[a + 1] = static_cast<int>(el.d_ops.size());
  }
}

void Assembler::outputs(const Model& model, Dae& dae) {
  std::map<const Component*, const Dae::Slot*> slot_of;
  for (const Dae::Slot& slot : dae.slots_) slot_of[slot.component] = &slot;
  for (const auto& owned : model.components()) {  // declaration order
    const Dae::Slot& slot = *slot_of.at(owned.get());
    const Component& c = *owned;
    for (int j = 0; j < c.n_local(); ++j) {
      dae.output_names_.push_back(c.full_name(j));
      dae.output_vars_.push_back(slot.global[j]);
    }
  }
  for (const auto& owned : dae.owned_) {  // the loop cuts
    const Dae::Slot& slot = *slot_of.at(owned.get());
    for (int j = 0; j < owned->n_local(); ++j) {
      dae.output_names_.push_back(owned->full_name(j));
      dae.output_vars_.push_back(slot.global[j]);
    }
  }
  for (const Dae::Slot& slot : dae.slots_)  // the dummy derivatives, der(rev2.phi)
    for (std::size_t k = 0; k < slot.dummy_target.size(); ++k) {
      const int v = slot.global[slot.component->n_local() + k];
      dae.output_names_.push_back(dae.full_names_[v]);
      dae.output_vars_.push_back(v);
    }
  for (const auto& owned : model.components()) {  // derived outputs, computed at rows
    const Component& c = *owned;
    const std::vector<std::string> names = c.derived_output_names();
    if (names.empty()) continue;
    dae.derived_slots_.emplace_back(static_cast<int>(slot_of.at(&c) - dae.slots_.data()),
                                    static_cast<int>(dae.derived_names_.size()));
    for (const std::string& n : names) dae.derived_names_.push_back(c.name() + "." + n);
  }
  for (std::size_t k = 0; k < dae.output_names_.size(); ++k)
    dae.aliases_.emplace_back(dae.output_names_[k], dae.output_vars_[k]);
  std::sort(dae.aliases_.begin(), dae.aliases_.end());
}

}  // namespace flexframe
