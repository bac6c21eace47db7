// flexframe/core/loop_cut.hpp — the constraint that closes a kinematic loop where the assembler cut
// it.
//
// The assembler (core/loop_closure.cpp) cuts every closed loop at one edge: that edge's frame
// (frame_b of a joint or body, the frame of a source) moves to a node of its own, and a LoopCut
// joins that node (frame_a) to the node the rest of the tree determines (frame_b). Its six
// constraints, in frame_b:
//   k = 1..3  the position of frame_a's origin relative to frame_b's, T_b·(r_a − r_b) = 0
//   k = 4..6  the relative rotation, vee(skew(T_a·T_bᵀ)) = 0 (small-angle, zero at closure)
// Each kept constraint is stated at three levels, the position form and its first and second
// derivatives on the constraint manifold (T_b·(v_a − v_b), T_relᵀ·w_a − w_b; T_b·(a_a − a_b),
// T_relᵀ·z_a − z_b): the differentiated equations of the index reduction, whose dummy
// derivatives the assembler gives to as many loop coordinates. A constraint the others imply (the
// out-of-plane ones of a planar loop) is dropped, and its cut flow is zero instead. The flows
// pass through: the cut force and torque on frame_a are those on frame_b, turned into frame_a.
// Equations: 6 (flows) + 3 per kept constraint + 1 per dropped one.
#pragma once

#include <array>
#include <string>

#include "flexframe/core/component.hpp"

namespace flexframe {

/// The six position-level closure residuals of a cut (see above), frame_a against frame_b.
template <class S>
Eigen::Matrix<S, 6, 1> loop_closure_residual(const Vec3<S>& r_a, const Mat3<S>& T_a,
                                             const Vec3<S>& r_b, const Mat3<S>& T_b) {
  const Mat3<S> R = T_a * T_b.transpose();  // frame_b coordinates -> frame_a coordinates
  Eigen::Matrix<S, 6, 1> c;
  c.template head<3>() = T_b * (r_a - r_b);
  // T_a = (I − [θ]×)·T_b for a small rotation θ of frame_a about frame_b's axes
  c(3) = S(0.5) * (R(1, 2) - R(2, 1));
  c(4) = S(0.5) * (R(2, 0) - R(0, 2));
  c(5) = S(0.5) * (R(0, 1) - R(1, 0));
  return c;
}

/// Name of closure constraint k (0-based): r[1..3], phi[1..3].
std::string loop_constraint_name(int k);

class LoopCut : public ComponentBase<LoopCut> {
 public:
  /// kept[k]: constraint k is stated (at three levels); else its cut flow component is zero.
  LoopCut(const std::string& name, const std::array<bool, 6>& kept);
  const char* type() const override { return "LoopCut"; }

  Frame frame_a{this, "frame_a"};  ///< the cut edge's side
  Frame frame_b{this, "frame_b"};  ///< the tree's side

  const std::array<bool, 6>& kept() const { return kept_; }
  /// Warns when a dropped (redundant) constraint is not met on a solution: the assembler judged
  /// it implied at the start, and a mechanism that leaves that configuration (a bifurcation,
  /// a loop that was planar only at the start) would run with the loop open there.
  void check_solution(const Eval<double>& x, std::vector<std::string>& warnings) const override;

  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    const Mat3<S> T_a = x.T(frame_a), T_b = x.T(frame_b);
    const Mat3<S> R = T_a * T_b.transpose();
    const Eigen::Matrix<S, 6, 1> pos =
        loop_closure_residual<S>(x.r_0(frame_a), T_a, x.r_0(frame_b), T_b);
    Eigen::Matrix<S, 6, 1> vel, acc;
    vel.template head<3>() = T_b * (x.v_0(frame_a) - x.v_0(frame_b));
    vel.template tail<3>() = R.transpose() * x.w(frame_a) - x.w(frame_b);
    acc.template head<3>() = T_b * (x.a_0(frame_a) - x.a_0(frame_b));
    acc.template tail<3>() = R.transpose() * x.z(frame_a) - x.z(frame_b);
    const Vec3<S> f_b = x.f(frame_b), t_b = x.t(frame_b);
    for (int k = 0; k < 6; ++k) {
      if (kept_[k]) {
        r(pos_, rows_[k]) = pos(k);
        r(vel_, rows_[k]) = vel(k);
        r(acc_, rows_[k]) = acc(k);
      } else {
        r(zero_, rows_[k]) = k < 3 ? f_b(k) : t_b(k - 3);
      }
    }
    r.set(f_, Vec3<S>(x.f(frame_a) + R * f_b));  // massless, coincident at closure
    r.set(t_, Vec3<S>(x.t(frame_a) + R * t_b));
  }

 private:
  void declare(Declaration& d) override;
  std::array<bool, 6> kept_;
  std::array<int, 6> rows_{};  ///< constraint k -> its row in pos_/vel_/acc_ or in zero_
  Eqs pos_, vel_, acc_, zero_, f_, t_;
};

}  // namespace flexframe
