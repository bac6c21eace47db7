#include "flexframe/components/fixed_translation.hpp"

namespace flexframe {

FixedTranslation::FixedTranslation(const std::string& name, const Params& p)
    : ComponentBase(name), p_(p) {
  edge(frame_a, frame_b);
}

void FixedTranslation::declare(Declaration& d) {
  for (int i = 0; i < 3; ++i)
    require(std::isfinite(p_.r_AB(i)), *this, "r_AB[" + std::to_string(i + 1) + "]",
            "offset must be finite [m]", p_.r_AB(i));
  e_ = declare_frame_equations(d, "kin");
  f_ = d.equations("flow.f", 3, EqKind::kFlow);
  t_ = d.equations("flow.t", 3, EqKind::kFlow);
}

FixedTranslation::FixedTranslation(const std::string& name) : FixedTranslation(name, Params{}) {}

}  // namespace flexframe
