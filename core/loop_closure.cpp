// core/loop_closure.cpp — the assembler's close_loops stage: cutting closed kinematic loops and
// reducing their index with dummy derivatives.
//
// spanning_forest leaves every closed loop's last link out of the forest (its cut). Here:
//  1. The cut frame moves to a node of its own; a LoopCut (flexframe/core/loop_cut.hpp) joins that
//  node to
//     the node the tree determines, stating the six closure constraints at position, velocity
//     and acceleration level.
//  2. The position kinematics of the opened tree (every equation block at EqLevel::kPosition:
//     the poses of the nodes from the coordinates) are solved by Newton from the start values,
//     and their sensitivity to the coordinates (the states they read) is the linear solve
//     dP/dq = −(∂F/∂P)⁻¹·∂F/∂q. Through it the closure constraints' Jacobian G = ∂c/∂q.
//  3. Redundant constraints: the rows of G that the others span (column-pivoted QR on Gᵀ) are
//     dropped; their cut flows are zero (a planar loop's three out-of-plane constraints).
//  4. State selection: as many coordinates as constraints are kept dependent, the columns of G
//     chosen greedily, most independent first, joints before bodies and the cut edge's own first.
//     Each dependent coordinate q and its rate v (the state in der(q) = v) become algebraic; their
//     y' become dummy derivatives (Mattsson–Söderlind), unknowns of their own (index stage). The
//     velocity and acceleration forms of the constraints are the differentiated equations, so
//     the system is index 1 again with the position constraints kept: no drift.
//  5. The dependent coordinates are solved from the independent ones (Newton on the position
//     kinematics and the kept constraints), so the run starts on the closed configuration; a
//     dropped constraint that is not met there means the loop cannot close at all.
// The choice is made once, at the start: a mechanism that passes through a configuration where
// the chosen coordinates lose rank (a four-bar's toggle) needs another cut or other start values.
#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "assembler_internal.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/loop_cut.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

using SparseMatrixd = Eigen::SparseMatrix<double>;

std::string loop_text(const LoopCutSite& cut) {
  std::vector<std::string> names;
  for (const Component* c : cut.loop) names.push_back(c->name());
  return join(names, " -> ");
}

/// What the helpers here need of a Dae::Slot (private to the Dae and its Assembler).
struct SlotView {
  const Component* component;
  const std::vector<int>* global;  ///< local variable -> full variable
  int eq_offset;
};

/// The position kinematics of a probe Dae (full numbering, no reduction): rows, unknowns and
/// the coordinates they read, with AD evaluation of residual and Jacobians.
class PositionSystem {
 public:
  explicit PositionSystem(const std::vector<SlotView>& slots) {
    for (const SlotView& slot : slots) {
      const Component& c = *slot.component;
      Part part{&slot, {}, {}};
      for (const EqBlock& b : c.equation_blocks())
        if (b.level == EqLevel::kPosition)
          for (int i = b.offset; i < b.offset + b.count; ++i) {
            part.rows.emplace_back(i, static_cast<int>(rows_.size()));
            rows_.push_back(slot.eq_offset + i);
          }
      if (!part.rows.empty()) parts_.push_back(std::move(part));
    }
  }
  /// Fixes the unknowns and coordinates from the incidence of the position rows.
  void classify(const graph::Incidence& incidence, const std::vector<bool>& differential) {
    std::vector<bool> is_row(incidence.n_equations, false);
    for (int e : rows_) is_row[e] = true;
    std::map<int, bool> read;  // variable -> differential
    for (int e : rows_)
      for (const auto& entry : incidence.equations[e]) {
        if (entry.on_derivative)
          throw std::logic_error("close_loops: a position-level equation reads a derivative");
        read[entry.variable] = differential[entry.variable];
      }
    for (auto [v, diff] : read) {
      if (diff) {
        coord_at_[v] = static_cast<int>(coords_.size());
        coords_.push_back(v);
      } else {
        unknown_at_[v] = static_cast<int>(unknowns_.size());
        unknowns_.push_back(v);
      }
    }
    for (Part& p : parts_) {
      const int n = p.slot->component->n_local();
      for (int j = 0; j < n; ++j) {
        const int v = (*p.slot->global)[j];
        if (unknown_at_.count(v) || coord_at_.count(v)) p.seeds.push_back(j);
      }
    }
  }
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<int>& unknowns() const { return unknowns_; }
  const std::vector<int>& coords() const { return coords_; }
  int unknown_at(int v) const {
    const auto it = unknown_at_.find(v);
    return it == unknown_at_.end() ? -1 : it->second;
  }
  int coord_at(int v) const {
    const auto it = coord_at_.find(v);
    return it == coord_at_.end() ? -1 : it->second;
  }
  /// r, ∂r/∂unknowns and ∂r/∂coords at the full vector y (y' = 0) and time t, sparse.
  void evaluate(const std::vector<double>& y, double t, Eigen::VectorXd& r, SparseMatrixd& J_u,
                SparseMatrixd& J_x) const {
    const int m = static_cast<int>(rows_.size());
    r.setZero(m);
    std::vector<Eigen::Triplet<double>> tu, tx;
    for (const Part& p : parts_) {
      const Component& c = *p.slot->component;
      const int n = c.n_local();
      std::vector<Dual> yl(n), ypl(n, Dual(0.0)), res(c.n_equations());
      ComponentScratch<Dual> scratch(c);
      const int n_seeds = static_cast<int>(p.seeds.size());
      for (int first = 0; first < std::max(1, n_seeds); first += kChunk) {
        for (int j = 0; j < n; ++j) yl[j] = Dual(y[(*p.slot->global)[j]]);
        const int last = std::min(n_seeds, first + kChunk);
        for (int k = first; k < last; ++k) yl[p.seeds[k]].t.d[k - first] = 1.0;
        for (auto& v : res) v = Dual(0.0);
        Eval<Dual> x(yl.data(), ypl.data(), t, scratch.get());
        Residual<Dual> out(res.data());
        c.residual(x, out);
        for (auto [i, row] : p.rows) {
          if (first == 0) r(row) = res[i].v;
          for (int k = first; k < last; ++k) {
            const int v = (*p.slot->global)[p.seeds[k]];
            const double d = res[i].t.d[k - first];
            if (d == 0.0) continue;
            const int u = unknown_at(v);
            if (u >= 0)
              tu.emplace_back(row, u, d);
            else
              tx.emplace_back(row, coord_at(v), d);
          }
        }
      }
    }
    J_u.resize(m, static_cast<int>(unknowns_.size()));
    J_u.setFromTriplets(tu.begin(), tu.end());
    J_x.resize(m, static_cast<int>(coords_.size()));
    J_x.setFromTriplets(tx.begin(), tx.end());
  }
  /// The component that owns position row k.
  const Component& row_owner(int k) const {
    for (const Part& p : parts_)
      for (auto [i, row] : p.rows)
        if (row == k) return *p.slot->component;
    throw std::logic_error("close_loops: no such position row");
  }

 private:
  struct Part {
    const SlotView* slot;
    std::vector<std::pair<int, int>> rows;  ///< (local equation, row)
    std::vector<int> seeds;                 ///< locals that are unknowns or coordinates
  };
  std::vector<Part> parts_;
  std::vector<int> rows_, unknowns_, coords_;
  std::map<int, int> unknown_at_, coord_at_;
};

/// The 12 pose variables (r_0, then T row-major) of a frame, in full numbering.
std::array<int, 12> pose_of(const SlotView& slot, const Frame& f) {
  std::array<int, 12> p{};
  for (int k = 0; k < 12; ++k) p[k] = (*slot.global)[f.local() + k];
  return p;
}

/// The closure residual c (6) of frame a against frame b and its Jacobian (6 × 24) with
/// respect to (pose of a, pose of b).
void closure(const std::vector<double>& y, const std::array<int, 12>& a,
             const std::array<int, 12>& b, Eigen::Matrix<double, 6, 1>& c,
             Eigen::Matrix<double, 6, 24>& C) {
  for (int first = 0; first < 24; first += kChunk) {
    Dual in[24];
    for (int k = 0; k < 24; ++k) {
      in[k] = Dual(y[k < 12 ? a[k] : b[k - 12]]);
      if (k >= first && k < first + kChunk) in[k].t.d[k - first] = 1.0;
    }
    auto vec = [&](int o) { return Vec3<Dual>(in[o], in[o + 1], in[o + 2]); };
    auto mat = [&](int o) {
      Mat3<Dual> T;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) T(i, j) = in[o + 3 + 3 * i + j];
      return T;
    };
    const Eigen::Matrix<Dual, 6, 1> r =
        loop_closure_residual<Dual>(vec(0), mat(0), vec(12), mat(12));
    for (int i = 0; i < 6; ++i) {
      c(i) = r(i).v;
      for (int k = first; k < std::min(24, first + kChunk); ++k) C(i, k) = r(i).t.d[k - first];
    }
  }
}

}  // namespace

Assembler::LoopPlan Assembler::close_loops(Topology& t, Dae& dae) {
  LoopPlan plan;
  if (t.cuts.empty()) return plan;
  StructureReport& report = dae.report_;
  for (LoopCutSite& cut : t.cuts) {
    cut.cut_node = t.n_nodes();
    t.move_frame(cut.frame, cut.cut_node);
  }

  // the opened tree, numbered as the index stage numbers it (no loop cuts, no reduction)
  Dae probe;
  probe.report_.model_name = report.model_name;
  index(t, plan, probe);
  const graph::Incidence incidence = pattern(probe);
  std::vector<SlotView> slots;
  for (const Dae::Slot& s : probe.slots_) slots.push_back({s.component, &s.global, s.eq_offset});
  std::map<const Component*, const SlotView*> slot_of;
  for (const SlotView& s : slots) slot_of[s.component] = &s;
  PositionSystem ps(slots);
  ps.classify(incidence, probe.differential_);
  const int n_u = static_cast<int>(ps.unknowns().size());
  const int n_x = static_cast<int>(ps.coords().size());
  std::string all_loops;  // for messages about the kinematics of every loop at once
  for (const LoopCutSite& cut : t.cuts)
    all_loops += (all_loops.empty() ? "" : "; ") + loop_text(cut);
  if (n_u != static_cast<int>(ps.rows().size()))
    throw ModelError(report.model_name +
                     ": loop closing needs the poses from the position-level "
                     "equations alone, but they are " +
                     std::to_string(ps.rows().size()) + " equations for " + std::to_string(n_u) +
                     " unknowns (loop " + all_loops + ")");

  std::vector<double> y = probe.start_;
  Eigen::VectorXd r;
  SparseMatrixd J_u, J_x;
  Eigen::SparseLU<SparseMatrixd> lu;
  auto factor = [&](const SparseMatrixd& J, const char* what) {
    lu.compute(J);
    if (lu.info() != Eigen::Success)
      throw ModelError(report.model_name + ": " + what + " (loop " + all_loops + ")");
  };
  for (int iteration = 0;; ++iteration) {  // the opened tree's poses from the coordinates
    if (iteration == 50)
      throw ModelError(report.model_name + ": the position kinematics of the opened loop did " +
                       "not converge from the start values (loop " + all_loops + ")");
    ps.evaluate(y, 0.0, r, J_u, J_x);
    factor(J_u, "the position kinematics of the opened loop are singular at the start values");
    const Eigen::VectorXd step = lu.solve(r);
    double change = 0.0;
    for (int k = 0; k < n_u; ++k) {
      y[ps.unknowns()[k]] -= step(k);
      change = std::max(change, std::abs(step(k)) / (1.0 + std::abs(y[ps.unknowns()[k]])));
    }
    if (change <= 1e-14) break;
  }
  ps.evaluate(y, 0.0, r, J_u, J_x);
  factor(J_u, "the position kinematics of the opened loop are singular at the start values");

  // per cut: the poses of its two sides, in full numbering
  const int n_cuts = static_cast<int>(t.cuts.size());
  std::vector<std::array<int, 12>> side_a(n_cuts), side_b(n_cuts);
  for (int i = 0; i < n_cuts; ++i) {
    const LoopCutSite& cut = t.cuts[i];
    side_a[i] = pose_of(*slot_of.at(cut.component), *cut.frame);
    const Frame* other = t.frames[t.node_frames[cut.tree_node].at(0)];
    side_b[i] = pose_of(*slot_of.at(&other->owner()), *other);
  }
  const int m = 6 * n_cuts;
  // the constraints c and ∂c/∂(position unknowns), dense: m rows
  auto constraints = [&](Eigen::VectorXd& c, Eigen::MatrixXd& C_u) {
    c.setZero(m);
    C_u.setZero(m, n_u);
    for (int i = 0; i < n_cuts; ++i) {
      Eigen::Matrix<double, 6, 1> ci;
      Eigen::Matrix<double, 6, 24> Ci;
      closure(y, side_a[i], side_b[i], ci, Ci);
      c.segment<6>(6 * i) = ci;
      for (int k = 0; k < 24; ++k) {
        const int u = ps.unknown_at(k < 12 ? side_a[i][k] : side_b[i][k - 12]);
        if (u < 0) throw std::logic_error("close_loops: a cut's pose is not a position unknown");
        C_u.block<6, 1>(6 * i, u) += Ci.col(k);
      }
    }
  };
  Eigen::VectorXd c;
  Eigen::MatrixXd C_u;
  // G = ∂c/∂q = −C_u·J_u⁻¹·J_x at the current y, through Z = J_u⁻ᵀ·C_uᵀ (m solves, not one
  // per coordinate)
  Eigen::MatrixXd Z(n_u, m);
  auto constraint_jacobian = [&]() {
    ps.evaluate(y, 0.0, r, J_u, J_x);
    constraints(c, C_u);
    Eigen::SparseLU<SparseMatrixd> lut;
    const SparseMatrixd J_ut = J_u.transpose();
    lut.compute(J_ut);
    if (lut.info() != Eigen::Success)
      throw ModelError(report.model_name + ": the position kinematics of the loop " + all_loops +
                       " are singular");
    for (int k = 0; k < m; ++k) Z.col(k) = lut.solve(Eigen::VectorXd(C_u.row(k).transpose()));
    return Eigen::MatrixXd(-(Z.transpose() * J_x));  // m × n_x
  };
  const Eigen::MatrixXd G = constraint_jacobian();
  // the position rows that depend on time (a prescribed coordinate, s = s(t)): a change of one
  // is a motion the loop must take as well; G_t holds the constraints' sensitivity to each
  std::vector<int> time_rows;
  {
    Eigen::VectorXd r_t;
    SparseMatrixd unused_u, unused_x;
    std::vector<bool> moves(ps.rows().size(), false);
    for (double t_probe : {0.37, 1.3, 2.9, 7.1, 23.0}) {
      ps.evaluate(y, t_probe, r_t, unused_u, unused_x);
      for (int k = 0; k < r_t.size(); ++k)
        if (r_t(k) != r(k)) moves[k] = true;
    }
    for (std::size_t k = 0; k < moves.size(); ++k)
      if (moves[k]) time_rows.push_back(static_cast<int>(k));
  }
  Eigen::MatrixXd G_t(m, static_cast<int>(time_rows.size()));
  for (std::size_t k = 0; k < time_rows.size(); ++k) G_t.col(k) = -Z.row(time_rows[k]).transpose();

  // the coordinates with a rate: q whose only derivative use is der(q) = v, v a state
  std::vector<std::vector<int>> derivative_uses(probe.n_);
  for (int e = 0; e < incidence.n_equations; ++e)
    for (const auto& entry : incidence.equations[e])
      if (entry.on_derivative) derivative_uses[entry.variable].push_back(e);
  std::vector<int> rate(n_x, -1);
  for (int k = 0; k < n_x; ++k) {
    const int q = ps.coords()[k];
    auto& uses = derivative_uses[q];
    uses.erase(std::unique(uses.begin(), uses.end()), uses.end());
    if (uses.size() != 1) continue;
    std::set<std::pair<int, bool>> entries;
    for (const auto& entry : incidence.equations[uses[0]])
      entries.insert({entry.variable, entry.on_derivative});
    if (entries.size() != 2 || !entries.count({q, true})) continue;
    for (auto [v, on_derivative] : entries)
      if (v != q && !on_derivative && probe.differential_[v]) rate[k] = v;
  }
  // which component owns a variable, and as which internal
  std::map<int, std::pair<const Component*, int>> owner_of;
  for (const Dae::Slot& s : probe.slots_) {
    const int n_frame_vars = static_cast<int>(s.component->frames().size()) * FrameLayout::size;
    for (int k = 0; k < s.component->n_internal(); ++k)
      owner_of[s.global[n_frame_vars + k]] = {s.component, k};
  }

  // the loop a constraint row belongs to, for messages
  auto loop_of_row = [&](int i) { return loop_text(t.cuts[i / 6]); };
  auto constraint_text = [&](int i) {
    return t.cuts[i / 6].component->name() + ".cut " + loop_constraint_name(i % 6);
  };

  // G's columns of the coordinates with a rate, and the prescribed motions' columns, with
  // entries at rounding level (1e-12 of the largest) set to zero: scaled up with their row,
  // they would pass for a coupling
  // Each matrix is judged on its own scale: the coordinates' columns alone, and with the
  // prescribed motions' columns, so that a large drive column cannot hide a coordinate's
  auto floored_and_scaled = [&](Eigen::MatrixXd M) {
    for (int k = 0; k < n_x; ++k)
      if (rate[k] < 0) M.col(k).setZero();
    const double g_max = M.size() > 0 ? M.cwiseAbs().maxCoeff() : 0.0;
    M = M.unaryExpr([g_max](double g) { return std::abs(g) <= 1e-12 * g_max ? 0.0 : g; });
    for (int i = 0; i < M.rows() && M.cols() > 0; ++i) {  // each row scaled to its largest
      const double scale = M.row(i).cwiseAbs().maxCoeff();
      if (scale > 0.0) M.row(i) /= scale;
    }
    return M;
  };
  Eigen::MatrixXd G_aug(m, n_x + G_t.cols());
  G_aug << G, G_t;
  const Eigen::MatrixXd Gs = floored_and_scaled(G), Gs_aug = floored_and_scaled(G_aug);
  // the rows independent of the others: the coordinates' columns, then with the prescribed
  // motions' columns too; a row independent only through a prescribed motion is a constraint
  // the motion breaks and no coordinate restores
  constexpr double kRankThreshold = 1e-9;  // far above rounding (1e-16·n), below any coupling
  auto independent_rows = [&](const Eigen::MatrixXd& M) {
    std::vector<int> rows;
    if (M.cols() == 0) return rows;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M.cols(), M.rows());
    qr.setThreshold(kRankThreshold);
    qr.compute(M.transpose());
    for (int k = 0; k < qr.rank(); ++k) rows.push_back(qr.colsPermutation().indices()(k));
    std::sort(rows.begin(), rows.end());
    return rows;
  };
  const std::vector<int> kept_rows = independent_rows(Gs);
  const int rank = static_cast<int>(kept_rows.size());
  // screening: can a prescribed motion move a constraint the coordinates do not control? Then
  // the dropped constraints are checked again at later times, below
  const bool driven_rows =
      G_t.cols() > 0 && static_cast<int>(independent_rows(Gs_aug).size()) > rank;

  // state selection: `rank` columns of G on the kept rows, greedily the most independent one
  // (its part outside the span of those chosen, against its own size), by priority: joints
  // before bodies, the cut components' own first, and a coordinate given a start rate last
  // (its rate is kept only if it stays independent)
  std::set<const Component*> cut_components;
  for (const LoopCutSite& cut : t.cuts) cut_components.insert(cut.component);
  auto priority = [&](int k) {
    const Component* owner = owner_of.at(ps.coords()[k]).first;
    return 4 * (owner->cut_preference() == CutPreference::kJoint ? 0 : 1) +
           2 * (probe.start_[rate[k]] != 0.0 ? 1 : 0) + (cut_components.count(owner) ? 0 : 1);
  };
  Eigen::MatrixXd Gk(rank, n_x);
  for (int i = 0; i < rank; ++i) Gk.row(i) = Gs.row(kept_rows[i]);
  std::vector<int> chosen;
  Eigen::MatrixXd basis(rank, 0);
  for (int level = 0; level < 8 && static_cast<int>(chosen.size()) < rank; ++level) {
    while (static_cast<int>(chosen.size()) < rank) {
      int best = -1;
      double best_ratio = 1e-6;  // an independent part below this is too close to singular
      for (int k = 0; k < n_x; ++k) {
        if (rate[k] < 0 || priority(k) != level ||
            std::find(chosen.begin(), chosen.end(), k) != chosen.end())
          continue;
        const double size = Gk.col(k).norm();
        if (size == 0.0) continue;
        const Eigen::VectorXd outside = Gk.col(k) - basis * (basis.transpose() * Gk.col(k));
        const double ratio = outside.norm() / size;
        if (ratio > best_ratio) {
          best_ratio = ratio;
          best = k;
        }
      }
      if (best < 0) break;
      Eigen::VectorXd e = Gk.col(best) - basis * (basis.transpose() * Gk.col(best));
      e.normalize();
      basis.conservativeResize(Eigen::NoChange, basis.cols() + 1);
      basis.col(basis.cols() - 1) = e;
      chosen.push_back(best);
    }
  }
  if (static_cast<int>(chosen.size()) < rank)
    throw ModelError(report.model_name + ": the loop " + all_loops +
                     " starts too near a singular configuration: no " + std::to_string(rank) +
                     " of its coordinates control its " + std::to_string(rank) +
                     " constraints well (a four-bar at its toggle); give other start values");
  std::sort(chosen.begin(), chosen.end());

  // close the loops at time tau: the dependent coordinates from the independent ones (and from
  // the prescribed motions at tau), by Newton on the position kinematics and the kept
  // constraints; false if it does not converge
  const int n_d = static_cast<int>(chosen.size());
  auto close = [&](double tau) {
    for (int iteration = 0;; ++iteration) {
      ps.evaluate(y, tau, r, J_u, J_x);
      constraints(c, C_u);
      std::vector<Eigen::Triplet<double>> tj;
      for (int col = 0; col < n_u; ++col)
        for (SparseMatrixd::InnerIterator it(J_u, col); it; ++it)
          tj.emplace_back(it.row(), col, it.value());
      for (int d = 0; d < n_d; ++d)
        for (SparseMatrixd::InnerIterator it(J_x, chosen[d]); it; ++it)
          tj.emplace_back(it.row(), n_u + d, it.value());
      Eigen::VectorXd f(n_u + rank);
      f.head(n_u) = r;
      for (int i = 0; i < rank; ++i) {
        for (int u = 0; u < n_u; ++u)
          if (C_u(kept_rows[i], u) != 0.0) tj.emplace_back(n_u + i, u, C_u(kept_rows[i], u));
        f(n_u + i) = c(kept_rows[i]);
      }
      SparseMatrixd J(n_u + rank, n_u + n_d);
      J.setFromTriplets(tj.begin(), tj.end());
      lu.compute(J);
      if (lu.info() != Eigen::Success || iteration >= 50) return false;
      Eigen::VectorXd step = lu.solve(f);
      // at most half a radian (or metre) of a coordinate per step
      const double largest = n_d > 0 ? step.tail(n_d).cwiseAbs().maxCoeff() : 0.0;
      if (largest > 0.5) step *= 0.5 / largest;
      double change = 0.0;
      for (int k = 0; k < n_u; ++k) {
        y[ps.unknowns()[k]] -= step(k);
        change = std::max(change, std::abs(step(k)) / (1.0 + std::abs(y[ps.unknowns()[k]])));
      }
      for (int d = 0; d < n_d; ++d) {
        double& q = y[ps.coords()[chosen[d]]];
        q -= step(n_u + d);
        change = std::max(change, std::abs(step(n_u + d)) / (1.0 + std::abs(q)));
      }
      if (change <= 1e-14) {
        constraints(c, C_u);
        return true;
      }
    }
  };
  const std::vector<double> given = y;
  if (!close(0.0)) {
    std::ostringstream s;
    s << report.model_name << ": the loop " << all_loops
      << " cannot be closed from the start values";
    for (int i = 0; i < rank; ++i)
      s << (i ? ", " : " (") << constraint_text(kept_rows[i]) << " off by " << c(kept_rows[i]);
    s << (rank > 0 ? ")" : "") << "; give the joints start values nearer a closed configuration";
    throw ModelError(s.str());
  }
  double size = 1.0;  // the model's size [m], for the tolerance of a dropped position constraint
  for (int i = 0; i < n_cuts; ++i)
    for (int k = 0; k < 3; ++k) size = std::max(size, std::abs(y[side_b[i][k]]));
  auto dropped_off = [&]() {  // the first dropped constraint not met, or -1
    for (int i = 0; i < m; ++i)
      if (!std::binary_search(kept_rows.begin(), kept_rows.end(), i) &&
          std::abs(c(i)) > 1e-9 * (i % 6 < 3 ? size : 1.0))
        return i;
    return -1;
  };
  if (driven_rows && dropped_off() < 0) {
    // a prescribed motion may break a dropped constraint later: close the loop at a few times
    // after the start (from the start's configuration: small steps) and look again
    const std::vector<double> closed = y;
    std::set<std::string> drives;
    for (std::size_t k = 0; k < time_rows.size(); ++k)
      if (Gs_aug.col(n_x + k).norm() > 0.0) drives.insert(ps.row_owner(time_rows[k]).name());
    // times at irregular spacing (a sine is not zero at all of them), the drives' breakpoints
    // and just after them, in order, each closed from the last configuration that converged
    std::vector<double> times = {1.3e-4, 1.7e-3, 1.9e-2, 0.13, 0.37, 1.3, 2.9, 7.1, 23.0};
    for (const Component* comp : t.components) {
      std::vector<double> jumps;
      comp->breakpoints(jumps);
      for (double b : jumps)
        if (b > 0.0) times.insert(times.end(), {b, b * (1 + 1e-3) + 1e-3});
    }
    std::sort(times.begin(), times.end());
    int conclusive = 0;
    std::vector<double> last = closed;
    for (double tau : times) {
      if (!close(tau)) {  // not conclusive there; go on from the last that converged
        y = last;
        continue;
      }
      last = y;
      ++conclusive;
      const int i = dropped_off();
      if (i < 0) continue;
      throw ModelError(
          report.model_name + ": the prescribed motions of " +
          join(std::vector<std::string>(drives.begin(), drives.end()), ", ") +
          " over-constrain the loop " + loop_of_row(i) + ": at t = " + exact_text(tau) +
          " s they break its constraint " + loop_constraint_name(i % 6) + " by " +
          exact_text(c(i)) + (i % 6 < 3 ? " m" : " rad") +
          ", which no free coordinate of the loop can restore; free one of them, or give the "
          "loop a joint there");
    }
    if (conclusive == 0)
      throw ModelError(report.model_name + ": the prescribed motions of " +
                       join(std::vector<std::string>(drives.begin(), drives.end()), ", ") +
                       " move the loop " + all_loops +
                       " where no free coordinate follows, and the loop could not be closed at "
                       "any later time to check that they keep it closed");
    y = closed;
    constraints(c, C_u);
  }
  // a dropped constraint nothing in the loop can change must hold by the geometry itself; and
  // the rotation residual vanishes for a half turn too: the closed frames must agree within a
  // quarter turn (trace(T_a·T_bᵀ) = 1 + 2·cos of the angle between them)
  if (const int i = dropped_off(); i >= 0) {
    std::ostringstream s;
    s << report.model_name << ": the loop " << loop_of_row(i) << " cannot close: its "
      << "constraint " << loop_constraint_name(i % 6) << " at " << t.cuts[i / 6].frame->path()
      << " is off by " << exact_text(c(i)) << (i % 6 < 3 ? " m" : " rad")
      << ", and no coordinate of the loop changes it; the loop's lengths and axes must meet there";
    throw ModelError(s.str());
  }
  // the choice was made on the open configuration: on the closed one, the chosen coordinates
  // must still control the kept constraints (their block of G well conditioned)
  if (rank > 0) {
    const Eigen::MatrixXd Gc = floored_and_scaled(constraint_jacobian());
    Eigen::MatrixXd block(rank, rank);
    for (int i = 0; i < rank; ++i)
      for (int d = 0; d < rank; ++d) block(i, d) = Gc(kept_rows[i], chosen[d]);
    for (int d = 0; d < rank; ++d) {
      const double norm = block.col(d).norm();
      if (norm > 0.0) block.col(d) /= norm;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(block);
    const double smallest = svd.singularValues()(rank - 1);
    if (!(smallest > 1e-6))  // as the selection's own threshold
      throw ModelError(report.model_name + ": the loop " + all_loops +
                       " closes too near a singular configuration (its dependent coordinates' "
                       "constraint Jacobian has a relative singular value of " +
                       exact_text(smallest) +
                       "; a four-bar at its toggle); give other start values");
  }
  for (int i = 0; i < n_cuts; ++i) {
    Mat3d T_a, T_b;
    for (int k = 0; k < 9; ++k) {
      T_a(k / 3, k % 3) = y[side_a[i][3 + k]];
      T_b(k / 3, k % 3) = y[side_b[i][3 + k]];
    }
    const double cosine = 0.5 * ((T_a * T_b.transpose()).trace() - 1.0);
    if (cosine > 0.0) continue;
    throw ModelError(report.model_name + ": the loop " + loop_text(t.cuts[i]) + " closes with " +
                     t.cuts[i].frame->path() + " turned by " +
                     exact_text(std::round(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 /
                                           3.14159265358979323846)) +
                     " degrees against the frame it meets: the loop is closed the wrong way "
                     "round (check the start angles and the frames' orientations)");
  }

  for (int v : ps.unknowns()) plan.start[probe.var_names_[v]] = y[v];
  // the LoopCuts, and the report
  std::vector<std::string> dependent_names, dummies;
  for (int k : chosen)
    for (int v : {ps.coords()[k], rate[k]}) {
      const auto [owner, internal] = owner_of.at(v);
      plan.dependent[owner][internal] = y[v];
      const std::string name = owner->name() + "." + owner->variables()[internal].name;
      dependent_names.push_back(name);
      dummies.push_back("der(" + name + ")");
    }
  std::map<std::string, int> used;
  for (int i = 0; i < n_cuts; ++i) {
    const LoopCutSite& cut = t.cuts[i];
    std::array<bool, 6> kept{};
    std::vector<std::string> kept_names, dropped_names;
    for (int k = 0; k < 6; ++k) {
      kept[k] = std::binary_search(kept_rows.begin(), kept_rows.end(), 6 * i + k);
      (kept[k] ? kept_names : dropped_names).push_back(loop_constraint_name(k));
    }
    std::string name = cut.component->name() + ".cut";
    if (used[name]++ > 0) name += std::to_string(used[name]);
    auto lc = std::make_unique<LoopCut>(name, kept);
    lc->prepare(false, t.gravity);
    t.add_component(lc.get(), {cut.cut_node, cut.tree_node});
    report.loops.push_back("cut at " + cut.frame->path() + " (" + name + "), loop " +
                           loop_text(cut));
    report.loops.push_back(
        "  constraints, in " + t.frames[t.node_frames[cut.tree_node].at(0)]->path() + ": " +
        (kept_names.empty() ? std::string("none") : join(kept_names, ", ")) +
        " at position level, differentiated to velocity and acceleration level (" + name +
        ".closure.*)" +
        (dropped_names.empty() ? std::string()
                               : "; redundant, implied by the others, their cut flows zero: " +
                                     join(dropped_names, ", ")));
    dae.owned_.push_back(std::move(lc));
  }
  report.loops.push_back(dependent_names.empty()
                             ? std::string("  dependent coordinates: none")
                             : "  dependent coordinates (algebraic, with dummy derivatives " +
                                   join(dummies, ", ") + "): " + join(dependent_names, ", "));
  std::vector<std::string> rates;
  for (int k : chosen)
    if (probe.start_[rate[k]] != 0.0)
      rates.push_back(probe.var_names_[rate[k]] + " = " + exact_text(probe.start_[rate[k]]));
  if (!rates.empty())
    report.loops.push_back(
        "  start rates not kept (a dependent coordinate's rate follows from "
        "the independent ones): " +
        join(rates, ", "));
  std::vector<std::string> moved;
  for (int k : chosen) {
    const int v = ps.coords()[k];
    if (std::abs(y[v] - given[v]) > 1e-9 * (1.0 + std::abs(given[v])))
      moved.push_back(probe.var_names_[v] + " = " + exact_text(y[v]) + " (start value " +
                      exact_text(given[v]) + ")");
  }
  if (!moved.empty()) report.loops.push_back("  closed at the start: " + join(moved, ", "));
  return plan;
}

}  // namespace flexframe
