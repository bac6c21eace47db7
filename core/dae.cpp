#include "flexframe/core/dae.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include "flexframe/core/errors.hpp"

namespace flexframe {

Dae::Workspace Dae::make_workspace() const {
  Workspace ws;
  ws.y.resize(max_local_);
  ws.yp.resize(max_local_);
  ws.r.resize(max_eq_);
  ws.dy.resize(max_local_);
  ws.dyp.resize(max_local_);
  ws.dr.resize(max_eq_);
  ws.dense_dy.resize(max_dense_);
  ws.dense_dyp.resize(max_dense_);
  ws.scratch.resize(max_scratch_.scalars);
  ws.scratch_dual.resize(max_scratch_.scalars);
  ws.scratch_doubles.resize(max_scratch_.doubles);
  ws.assigned.resize(n_assigned_);
  ws.ext.resize(elimination_.n_ext);
  ws.dv.resize(elimination_.dv_start.empty() ? 0 : elimination_.dv_start.back());
  ws.zeros.assign(n_, 0.0);
  ws.y_ahead.resize(n_);
  ws.assigned_ahead.resize(n_assigned_);
  return ws;
}

namespace {

template <class S>
Scratch<S> scratch_of(std::vector<S>& scalars, std::vector<double>& doubles) {
  return {scalars.data(), scalars.size(), doubles.data(), doubles.size()};
}

}  // namespace

int Dae::try_find(const std::string& name) const {
  auto it = std::lower_bound(aliases_.begin(), aliases_.end(), name,
                             [](const auto& a, const std::string& n) { return a.first < n; });
  return (it != aliases_.end() && it->first == name) ? it->second : -1;
}

namespace {

/// Levenshtein distance, for suggesting names.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

int Dae::find(const std::string& name) const {
  const int v = try_find(name);
  if (v >= 0) return v;
  std::vector<std::pair<std::size_t, const std::string*>> near;
  for (const auto& alias : aliases_)
    near.emplace_back(edit_distance(name, alias.first), &alias.first);
  const std::size_t shown = std::min<std::size_t>(5, near.size());
  std::partial_sort(near.begin(), near.begin() + shown, near.end());
  std::string list;
  for (std::size_t k = 0; k < shown; ++k) list += (k ? ", " : "") + *near[k].second;
  throw ModelError("'" + name + "': no such variable in " + report_.model_name +
                   (list.empty() ? std::string() : "; closest names: " + list));
}

const Component* Dae::equation_owner(int i) const {
  return eq_owner_.at(i);
}

namespace {

/// The value of a full unknown from the solver's y and the assigned values.
template <class Substitution>
inline double value_of(const Substitution& s, const double* y, const double* assigned) {
  return s.col >= 0        ? s.scale * y[s.col]
         : s.assigned >= 0 ? s.scale * assigned[s.assigned]
                           : s.value;
}

}  // namespace

void Dae::expand(double t, const double* y, const double* yp, double* y_full, double* yp_full,
                 Workspace& ws) const {
  if (!yp) yp = ws.zeros.data();
  // y' of an assigned unknown: its rate along the motion, (v(t + δ, y + δ·y') − v(t, y))/δ with
  // y' held, as fixed_step.cpp does for the algebraic unknowns
  const double delta = 1e-7 * std::max(1.0, std::abs(t));
  if (yp_full && n_assigned_ > 0) {
    for (int i = 0; i < n_; ++i) ws.y_ahead[i] = y[i] + delta * yp[i];
    assign(t + delta, ws.y_ahead.data(), yp, ws);
    ws.assigned_ahead = ws.assigned;
  }
  assign(t, y, yp, ws);
  const int n = full_size();
  for (int v = 0; v < n; ++v) {
    const Substitution& s = subst_[v];
    y_full[v] = value_of(s, y, ws.assigned.data());
    if (!yp_full) continue;
    yp_full[v] = s.col >= 0 ? s.scale * yp[s.col]
                 : s.assigned >= 0
                     ? s.scale * (ws.assigned_ahead[s.assigned] - ws.assigned[s.assigned]) / delta
                     : 0.0;
  }
}

void Dae::restrict(const double* y_full, double* y) const {
  for (int i = 0; i < n_; ++i) y[i] = y_full[kept_[i]];
}

int Dae::solver_index(int v) const {
  const int col = subst_.at(v).col;
  return col >= 0 && kept_[col] == v ? col : -1;
}

namespace {

/// The component's local y and y' from the solver's (s.gather) and the assigned values. A
/// removed or assigned unknown is never differential, so its y' is zero.
template <class Slot, class S>
void gather(const Slot& s, const double* y, const double* yp, const double* assigned, S* y_local,
            S* yp_local) {
  const int n = static_cast<int>(s.gather.size());
  for (int j = 0; j < n; ++j) {
    y_local[j] = S(value_of(s.gather[j], y, assigned));
    yp_local[j] = S(s.differential[j] ? yp[s.gather[j].col] : 0.0);
  }
  // a dummy derivative is the y' of the loop coordinate it stands for
  const int n_local = n - static_cast<int>(s.dummy_target.size());
  for (std::size_t k = 0; k < s.dummy_target.size(); ++k)
    yp_local[s.dummy_target[k]] = y_local[n_local + k];
}

}  // namespace

void Dae::assign(double t, const double* y, const double* yp, Workspace& ws) const {
  // a group gathers its component's later assigned unknowns too, which its members do not read;
  // zeroed, so that no value depends on the calls before
  std::fill(ws.assigned.begin(), ws.assigned.end(), 0.0);
  for (const AssignGroup& g : groups_) {
    if (g.slot < 0) {  // a node's sum: the assigned flow is −Σ the others
      const SumRow& sum = sum_rows_[g.sum_row];
      double others = 0.0;
      for (const Substitution& term : sum.terms)
        if (term.assigned != sum.assigned) others += value_of(term, y, ws.assigned.data());
      ws.assigned[sum.assigned] = 0.0 - others;  // +0 for a load-free node, not −0
      continue;
    }
    const Slot& s = slots_[g.slot];
    gather(s, y, yp, ws.assigned.data(), ws.y.data(), ws.yp.data());
    for (const AssignGroup::Member& m : g.members) ws.y[m.local_var] = 0.0;
    Eval<double> x(ws.y.data(), ws.yp.data(), t, scratch_of(ws.scratch, ws.scratch_doubles));
    Residual<double> res(ws.r.data());
    s.component->residual(x, res);
    for (const AssignGroup::Member& m : g.members)
      ws.assigned[m.assigned] = 0.0 - ws.r[m.local_eq] / m.coefficient;  // +0, not −0
  }
}

void Dae::residual(double t, const double* y, const double* yp, double* r, Workspace& ws) const {
  assign(t, y, yp, ws);
  for (const Slot& s : slots_) {
    if (!s.active) continue;
    gather(s, y, yp, ws.assigned.data(), ws.y.data(), ws.yp.data());
    Eval<double> x(ws.y.data(), ws.yp.data(), t, scratch_of(ws.scratch, ws.scratch_doubles));
    if (s.eq_offset >= 0) {
      Residual<double> res(r + s.eq_offset);
      s.component->residual(x, res);
    } else {  // some equations were removed or assign: place the others
      Residual<double> res(ws.r.data());
      s.component->residual(x, res);
      for (std::size_t i = 0; i < s.row.size(); ++i)
        if (s.row[i] >= 0 && s.row[i] < n_) r[s.row[i]] = ws.r[i];
    }
  }
  // connection sets: Σ f = 0, Σ t = 0 over the frames of the set
  for (const SumRow& sum : sum_rows_) {
    if (sum.assigned >= 0) continue;
    double total = 0.0;
    for (const Substitution& term : sum.terms) total += value_of(term, y, ws.assigned.data());
    r[sum.row] = total;
  }
}

void Dae::check_solution(const double* y, Workspace& ws,
                         std::vector<std::pair<const Component*, std::string>>& warnings) const {
  std::vector<std::string> found;
  for (const Slot& s : slots_) {
    for (std::size_t j = 0; j < s.global.size(); ++j) {  // y is full: no substitution
      ws.y[j] = y[s.global[j]];
      ws.yp[j] = 0.0;
    }
    found.clear();
    const Eval<double> x(ws.y.data(), ws.yp.data(), 0.0,
                         scratch_of(ws.scratch, ws.scratch_doubles));
    s.component->check_solution(x, found);
    for (std::string& w : found) warnings.emplace_back(s.component, std::move(w));
  }
}

void Dae::derived_outputs(const double* y, double* out, Workspace& ws) const {
  for (const auto& [slot, first] : derived_slots_) {
    const Slot& s = slots_[static_cast<std::size_t>(slot)];
    for (std::size_t j = 0; j < s.global.size(); ++j) {  // y is full: no substitution
      ws.y[j] = y[s.global[j]];
      ws.yp[j] = 0.0;
    }
    const Eval<double> x(ws.y.data(), ws.yp.data(), 0.0,
                         scratch_of(ws.scratch, ws.scratch_doubles));
    s.component->derived_outputs(x, out + first);
  }
}

void Dae::jacobian(double t, double cj, const double* y, const double* yp, double* values,
                   Workspace& ws) const {
  // with assigned unknowns, the components' derivatives go into the extended Jacobian first
  const bool eliminating = n_assigned_ > 0;
  double* const out = eliminating ? ws.ext.data() : values;
  if (eliminating) assign(t, y, yp, ws);
  std::fill(out, out + (eliminating ? elimination_.n_ext : nnz()), 0.0);
  for (const Slot& s : slots_) {
    if (!s.in_jacobian) continue;
    const int n = s.component->n_local();  // the virtual locals (dummies) come after
    const int m = s.component->n_equations();
    gather(s, y, yp, ws.assigned.data(), ws.dy.data(), ws.dyp.data());
    // Column j of dF/dy + cj·dF/dy' is the derivative along y_j += ε, y'_j += cj·ε; columns of
    // one colour share a direction, each equation sees at most one of them.
    auto entry = s.jac.begin();
    auto seed = s.seeds.begin();
    for (int c0 = 0; c0 < s.n_colors; c0 += kChunk) {
      const int c1 = c0 + kChunk;
      auto first_seed = seed;
      for (; seed != s.seeds.end() && seed->first < c1; ++seed) {
        if (seed->second >= n) {  // a dummy derivative: an unknown of its own, no cj
          ws.dyp[s.dummy_target[seed->second - n]].t.d[seed->first - c0] = 1.0;
          continue;
        }
        ws.dy[seed->second].t.d[seed->first - c0] = 1.0;
        if (s.differential[seed->second]) ws.dyp[seed->second].t.d[seed->first - c0] = cj;
      }
      Eval<Dual> x(ws.dy.data(), ws.dyp.data(), t, scratch_of(ws.scratch_dual, ws.scratch_doubles));
      Residual<Dual> res(ws.dr.data());
      for (int i = 0; i < m; ++i) ws.dr[i] = Dual(0.0);
      s.component->residual(x, res);
      for (; entry != s.jac.end() && entry->color < c1; ++entry)
        out[entry->pos] += entry->scale * ws.dr[entry->local_eq].t.d[entry->color - c0];
      for (auto it = first_seed; it != seed; ++it) {
        if (it->second >= n) {
          ws.dyp[s.dummy_target[it->second - n]].t.d[it->first - c0] = 0.0;
          continue;
        }
        ws.dy[it->second].t.d[it->first - c0] = 0.0;
        ws.dyp[it->second].t.d[it->first - c0] = 0.0;
      }
    }
    if (s.n_dense > 0) {  // the rows the colouring left out
      gather(s, y, yp, ws.assigned.data(), ws.y.data(), ws.yp.data());
      const std::size_t size = static_cast<std::size_t>(s.n_dense) * n;
      std::fill(ws.dense_dy.begin(), ws.dense_dy.begin() + size, 0.0);
      std::fill(ws.dense_dyp.begin(), ws.dense_dyp.begin() + size, 0.0);
      Eval<double> x(ws.y.data(), ws.yp.data(), t, scratch_of(ws.scratch, ws.scratch_doubles));
      s.component->dense_jacobian(x, ws.dense_dy.data(), ws.dense_dyp.data());
      for (const DenseEntry& e : s.dense_jac) {
        const std::size_t row = static_cast<std::size_t>(e.row) * n;
        if (e.local_var >= n) {  // a dummy derivative's column: dF/dy' of its coordinate
          out[e.pos] += e.scale * ws.dense_dyp[row + s.dummy_target[e.local_var - n]];
          continue;
        }
        const std::size_t k = row + e.local_var;
        out[e.pos] +=
            e.scale * (ws.dense_dy[k] + (s.differential[e.local_var] ? cj * ws.dense_dyp[k] : 0.0));
      }
    }
  }
  for (const SumRow& sum : sum_rows_)
    for (std::size_t j = 0; j < sum.terms.size(); ++j) out[sum.pos[j]] += sum.terms[j].scale;
  if (eliminating) eliminate(values, ws);
}

void Dae::eliminate(double* values, Workspace& ws) const {
  // J = A − B·D⁻¹·C: the rows of dv = −D⁻¹·C in assignment order (D is lower triangular in
  // it: an assigning equation reads only earlier assigned unknowns), then J = A + B·dv
  const Elimination& e = elimination_;
  const double* ext = ws.ext.data();
  double* dv = ws.dv.data();
  std::fill(values, values + nnz(), 0.0);
  for (auto [p, q] : e.copy) values[q] = ext[p];
  for (int a = 0; a < n_assigned_; ++a) {
    std::fill(dv + e.dv_start[a], dv + e.dv_start[a + 1], 0.0);
    for (int k = e.c_start[a]; k < e.c_start[a + 1]; ++k)
      dv[e.c_ops[k].second] -= ext[e.c_ops[k].first];
    for (int k = e.d_start[a]; k < e.d_start[a + 1]; ++k) {
      const Elimination::Fma& op = e.d_ops[k];
      dv[op.d] -= ext[op.p] * dv[op.s];
    }
    const double inverse = 1.0 / ext[e.pivot[a]];
    for (int k = e.dv_start[a]; k < e.dv_start[a + 1]; ++k) dv[k] *= inverse;
  }
  for (const Elimination::Fma& op : e.b_ops) values[op.d] += ext[op.p] * dv[op.s];
}

std::string StructureReport::to_text() const {
  std::ostringstream s;
  s << "model " << model_name << ": " << n_components << " components, " << n_nodes
    << " connection sets (nodes), " << n_connections << " connections\n";
  s << "unknowns:  " << n_unknowns << " (" << states.size() << " states, "
    << n_unknowns - static_cast<int>(states.size()) << " algebraic)\n";
  s << "equations: " << n_equations << " (kinematic " << n_kinematic << ", flow " << n_flow
    << ", internal " << n_internal << ", connection sums " << n_connection << ")\n";
  if (reduction.enabled)
    s << "for the solver: " << reduction.unknowns << " unknowns, " << reduction.equations
      << " equations (removed: " << reduction.constants << " constants, " << reduction.aliases
      << " aliases, " << reduction.assignments << " assignments)\n";
  else
    s << "for the solver: " << reduction.unknowns << " unknowns (reduction off)\n";
  s << "states:";
  if (states.empty()) s << " none";
  for (std::size_t i = 0; i < states.size() && i < 40; ++i) s << " " << states[i];
  if (states.size() > 40) s << " ... (" << states.size() - 40 << " more)";
  s << "\nroots:";
  if (roots.empty()) s << " none (every tree is held by World or Fixed)";
  for (const auto& x : roots) s << " " << x;
  s << "\nkinematic trees:\n";
  for (const auto& x : trees) s << "  " << x << "\n";
  s << "loops: " << (loops.empty() ? "none" : "") << "\n";
  for (const auto& x : loops) s << "  " << x << "\n";
  s << "gravity: " << gravity << "\n";
  for (const auto& x : notes) s << x << "\n";
  s << "structural index: " << index << "\n";
  s << "BLT blocks: " << block_sizes.size() << ", sizes {";
  if (block_sizes.size() <= 80) {
    for (std::size_t i = 0; i < block_sizes.size(); ++i) s << (i ? "," : "") << block_sizes[i];
    s << "}\n";
  } else {
    std::map<int, int> histogram;
    for (int b : block_sizes) ++histogram[b];
    bool first = true;
    for (auto [size, count] : histogram) {
      s << (first ? "" : ", ") << size << " x" << count;
      first = false;
    }
    s << "} (size x count)\n";
  }
  s << "Jacobian: " << jacobian_passes << " AD passes of " << kChunk << " directions";
  if (dense_rows > 0) s << ", " << dense_rows << " dense rows by their own chain rule";
  s << "\n";
  s << "largest block: "
    << (block_sizes.empty() ? 0 : *std::max_element(block_sizes.begin(), block_sizes.end()))
    << "\n";
  return s.str();
}

}  // namespace flexframe
