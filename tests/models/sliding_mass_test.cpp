// SlidingMass: prescribed motion of a prismatic joint; the drive force and the world's reaction
// equal m·s̈(t) (Newton's second and third laws).
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

TEST(SlidingMass, DriveForceAndWorldReactionAreMassTimesAcceleration) {
  const double A = 0.1, f = 10.0, m = 1.0, w = 2 * 3.14159265358979323846 * f;
  auto a = test::assemble_named("SlidingMass");
  SolverOptions o;
  o.t_end = 0.3;
  o.dt_out = 1e-3;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  const auto tr = test::simulate_into_memory(a.dae, o);
  const double peak = m * A * w * w;  // 394.8 N
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const double acc = -A * w * w * std::sin(w * t);
    // IDA's Newton stops within its tolerance rtol·|s| + atol ≈ 1e-9
    EXPECT_NEAR(tr("slider.s", k), A * std::sin(w * t), 1e-9);
    worst = std::max(worst, std::abs(tr("slider.f", k) - m * acc) / peak);
    worst = std::max(worst, std::abs(tr("world.frame_b.f[1]", k) + m * acc) / peak);
    // across the slide the world carries the weight: its cut force is −m·g along y
    EXPECT_NEAR(tr("world.frame_b.f[2]", k), -m * 9.81, 1e-9);
  }
  // prescribed motion enters algebraically: the forces are exact up to the Newton tolerance
  EXPECT_LT(worst, 1e-8);
}

}  // namespace
}  // namespace flexframe
