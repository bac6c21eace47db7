// The exact AD Jacobian dF/dy + cj·dF/dy' against central differences of the residual, over the
// whole matrix (so a missing pattern entry fails too), at perturbed, non-consistent states.
#include <gtest/gtest.h>

#include <random>

#include "tests/support.hpp"

namespace flexframe {
namespace {

class JacobianOfModel : public ::testing::TestWithParam<const char*> {};

TEST_P(JacobianOfModel, MatchesCentralDifferences) {
  auto a = test::assemble_named(GetParam());
  const int n = a.dae.size();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> y = a.dae.start(), yp(n);
  for (int i = 0; i < n; ++i) {
    y[i] += 0.3 * u(rng);
    yp[i] = u(rng);
  }
  // central differences with h ≈ 1e-6 are accurate to ~1e-9 here; 1e-7 leaves margin
  for (double cj : {0.0, 1.0, 250.0})
    EXPECT_LT(test::jacobian_mismatch(a.dae, 0.013, cj, y, yp), 1e-7) << "cj = " << cj;
}

INSTANTIATE_TEST_SUITE_P(AllModels, JacobianOfModel,
                         ::testing::Values("Pendulum", "ReversedPendulum", "FreeFall",
                                           "SlidingMass"));

}  // namespace
}  // namespace flexframe
