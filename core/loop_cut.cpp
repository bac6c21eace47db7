#include "flexframe/core/loop_cut.hpp"

#include <cmath>

#include "flexframe/core/text.hpp"

namespace flexframe {

std::string loop_constraint_name(int k) {
  return (k < 3 ? "r[" : "phi[") + std::to_string(k % 3 + 1) + "]";
}

LoopCut::LoopCut(const std::string& name, const std::array<bool, 6>& kept)
    : ComponentBase(name), kept_(kept) {}

void LoopCut::declare(Declaration& d) {
  int n_kept = 0, n_dropped = 0;  // rows_[k]: k's place among the kept or the dropped
  for (int k = 0; k < 6; ++k) rows_[k] = kept_[k] ? n_kept++ : n_dropped++;
  // a block of size one per constraint, so that each row is named by its constraint
  // (closure.position.r[1], closure.velocity.r[1], ...); the blocks of a level are contiguous
  pos_ = vel_ = acc_ = zero_ = Eqs{};
  const char* const level_name[] = {"closure.position.", "closure.velocity.",
                                    "closure.acceleration."};
  const EqLevel level[] = {EqLevel::kPosition, EqLevel::kVelocity, EqLevel::kAcceleration};
  Eqs* const block[] = {&pos_, &vel_, &acc_};
  for (int l = 0; l < 3; ++l)
    for (int k = 0; k < 6; ++k) {
      if (!kept_[k]) continue;
      const Eqs e =
          d.equations(level_name[l] + loop_constraint_name(k), 1, EqKind::kKinematic, level[l]);
      if (block[l]->count == 0) *block[l] = Eqs{e.offset, 0};
      ++block[l]->count;
    }
  for (int k = 0; k < 6; ++k) {
    if (kept_[k]) continue;
    const std::string flow = std::string(k < 3 ? "f[" : "t[") + std::to_string(k % 3 + 1) + "]";
    const Eqs e = d.equations("redundant." + flow, 1, EqKind::kFlow);
    if (zero_.count == 0) zero_ = Eqs{e.offset, 0};
    ++zero_.count;
  }
  f_ = d.equations("flow.f", 3, EqKind::kFlow);
  t_ = d.equations("flow.t", 3, EqKind::kFlow);
}

void LoopCut::check_solution(const Eval<double>& x, std::vector<std::string>& warnings) const {
  const Eigen::Matrix<double, 6, 1> c =
      loop_closure_residual<double>(x.r_0(frame_a), x.T(frame_a), x.r_0(frame_b), x.T(frame_b));
  for (int k = 0; k < 6; ++k) {
    // 1e-6 m or rad: far above the Newton tolerance of a constraint that holds by geometry
    if (kept_[k] || std::abs(c(k)) <= 1e-6) continue;
    warnings.push_back(name() + ": the redundant constraint " + loop_constraint_name(k) +
                       " is off by " + exact_text(c(k)) + (k < 3 ? " m" : " rad") +
                       ": the loop has left the configuration in which the assembler found it "
                       "implied by the others, and is open there; cut it elsewhere or start it "
                       "elsewhere");
  }
}

}  // namespace flexframe
