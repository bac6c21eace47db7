#include "core/dae.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include "core/errors.hpp"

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

void Dae::expand(const double* y, const double* yp, double* y_full, double* yp_full) const {
  const int n = full_size();
  for (int v = 0; v < n; ++v) {
    const Substitution& s = subst_[v];
    y_full[v] = s.col >= 0 ? s.scale * y[s.col] : s.value;
    if (yp_full) yp_full[v] = s.col >= 0 ? s.scale * yp[s.col] : 0.0;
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

/// The component's local y and y' from the solver's (s.gather). A removed unknown is never
/// differential, so its y' is zero.
template <class Slot, class S>
void gather(const Slot& s, const double* y, const double* yp, S* y_local, S* yp_local) {
  const int n = static_cast<int>(s.gather.size());
  for (int j = 0; j < n; ++j) {
    const auto& g = s.gather[j];
    y_local[j] = S(g.col >= 0 ? g.scale * y[g.col] : g.value);
    yp_local[j] = S(s.differential[j] ? yp[g.col] : 0.0);
  }
}

}  // namespace

void Dae::residual(double t, const double* y, const double* yp, double* r, Workspace& ws) const {
  for (const Slot& s : slots_) {
    if (!s.active) continue;
    gather(s, y, yp, ws.y.data(), ws.yp.data());
    Eval<double> x(ws.y.data(), ws.yp.data(), t, scratch_of(ws.scratch, ws.scratch_doubles));
    if (s.eq_offset >= 0) {
      Residual<double> res(r + s.eq_offset);
      s.component->residual(x, res);
    } else {  // some equations were removed: place the others
      Residual<double> res(ws.r.data());
      s.component->residual(x, res);
      for (std::size_t i = 0; i < s.row.size(); ++i)
        if (s.row[i] >= 0) r[s.row[i]] = ws.r[i];
    }
  }
  // connection sets: Σ f = 0, Σ t = 0 over the frames of the set
  for (const ConnectionSum& c : sums_) {
    for (int k = 0; k < 6; ++k) {
      double sum = 0.0;
      for (int first : c.flows) sum += y[first + k];
      r[c.eq_offset + k] = sum;
    }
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

void Dae::jacobian(double t, double cj, const double* y, const double* yp, double* values,
                   Workspace& ws) const {
  std::fill(values, values + nnz(), 0.0);
  for (const Slot& s : slots_) {
    if (!s.active) continue;
    const int n = static_cast<int>(s.global.size());
    const int m = s.component->n_equations();
    gather(s, y, yp, ws.dy.data(), ws.dyp.data());
    // Column j of dF/dy + cj·dF/dy' is the derivative along y_j += ε, y'_j += cj·ε; columns of
    // one colour share a direction, each equation sees at most one of them.
    auto entry = s.jac.begin();
    auto seed = s.seeds.begin();
    for (int c0 = 0; c0 < s.n_colors; c0 += kChunk) {
      const int c1 = c0 + kChunk;
      auto first_seed = seed;
      for (; seed != s.seeds.end() && seed->first < c1; ++seed) {
        ws.dy[seed->second].t.d[seed->first - c0] = 1.0;
        if (s.differential[seed->second]) ws.dyp[seed->second].t.d[seed->first - c0] = cj;
      }
      Eval<Dual> x(ws.dy.data(), ws.dyp.data(), t, scratch_of(ws.scratch_dual, ws.scratch_doubles));
      Residual<Dual> res(ws.dr.data());
      for (int i = 0; i < m; ++i) ws.dr[i] = Dual(0.0);
      s.component->residual(x, res);
      for (; entry != s.jac.end() && entry->color < c1; ++entry)
        values[entry->pos] += entry->scale * ws.dr[entry->local_eq].t.d[entry->color - c0];
      for (auto it = first_seed; it != seed; ++it) {
        ws.dy[it->second].t.d[it->first - c0] = 0.0;
        ws.dyp[it->second].t.d[it->first - c0] = 0.0;
      }
    }
    if (s.n_dense > 0) {  // the rows the colouring left out
      gather(s, y, yp, ws.y.data(), ws.yp.data());
      const std::size_t size = static_cast<std::size_t>(s.n_dense) * n;
      std::fill(ws.dense_dy.begin(), ws.dense_dy.begin() + size, 0.0);
      std::fill(ws.dense_dyp.begin(), ws.dense_dyp.begin() + size, 0.0);
      Eval<double> x(ws.y.data(), ws.yp.data(), t, scratch_of(ws.scratch, ws.scratch_doubles));
      s.component->dense_jacobian(x, ws.dense_dy.data(), ws.dense_dyp.data());
      for (const DenseEntry& e : s.dense_jac) {
        const std::size_t k = static_cast<std::size_t>(e.row) * n + e.local_var;
        values[e.pos] +=
            e.scale * (ws.dense_dy[k] + (s.differential[e.local_var] ? cj * ws.dense_dyp[k] : 0.0));
      }
    }
  }
  for (const ConnectionSum& c : sums_)
    for (int p : c.pos) values[p] = 1.0;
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
      << " aliases)\n";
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
