#include "flexframe/components/fixed.hpp"

namespace flexframe {

namespace {
void check_rotation(const Component& c, const Mat3d& T) {
  const double err = (T * T.transpose() - Mat3d::Identity()).cwiseAbs().maxCoeff();
  require(err < 1e-9, c, "T", "orientation must be a rotation matrix; |T·Tᵀ − I| is", err);
  require(T.determinant() > 0.0, c, "T", "orientation must be right-handed; det(T) is",
          T.determinant());
}
}  // namespace

Fixed::Fixed(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  source(frame_b);
}

void Fixed::declare(Declaration& d) {
  require_finite(*this, "r", p_.r);
  require_finite(*this, "T", p_.T);
  check_rotation(*this, p_.T);
  eq_ = declare_frame_equations(d, "kin");
}

World::World(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  source(frame_b);
}

void World::declare(Declaration& d) {
  for (int i = 0; i < 3; ++i)
    require(std::isfinite(p_.g(i)), *this, "g[" + std::to_string(i + 1) + "]",
            "gravity must be finite", p_.g(i));
  eq_ = declare_frame_equations(d, "kin");
}

Fixed::Fixed(const std::string& name) : Fixed(name, Params{}) {}

World::World(const std::string& name) : World(name, Params{}) {}

}  // namespace flexframe
