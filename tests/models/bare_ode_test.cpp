// The bare linear ODE of a clamped-beam scene (models/bare_ode.hpp), the baseline of `flexframe
// bench overhead`: it must be the same physical system as the model it is built from, or the
// overhead ratio compares different work.
#include "models/bare_ode.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

TEST(BareLinearOde, FollowsTheLinearModelsHistoryItIsBuiltFrom) {
  // with the thesis's torque port and a clamp, the model's elastic equations are exactly
  // m_ff·q̈ + C·q̇ + K·q = Q (models/modal_reference.hpp): the two q histories differ only by
  // their integration errors, a few rtol of max|q| at rtol 1e-10; a missing load, a wrong sign
  // or the other damping shows at 1e-2 or more
  for (double material : {0.0, 1.0}) {
    auto a = test::assemble_named("ForceXZTorqueXZ", {{"material_damping", material}});
    const auto bare_model = bare_linear_ode(*a.model, a.dae);
    const Dae bare = assemble(*bare_model, "bare");
    EXPECT_EQ(bare.size(), 2 * 30);  // q and qd of the 5-element beam, nothing else
    const SolverOptions o = test::tight(0.05, 1e-3);
    const auto model_run = test::simulate_into_memory(a.dae, o);
    const auto bare_run = test::simulate_into_memory(bare, o);
    ASSERT_EQ(model_run.t.size(), bare_run.t.size());
    double gap = 0.0, size = 0.0;
    for (std::size_t k = 0; k < model_run.t.size(); ++k)
      for (int i = 1; i <= 30; ++i) {
        const std::string q = "beam.q[" + std::to_string(i) + "]";
        gap = std::max(gap, std::abs(model_run(q, k) - bare_run(q, k)));
        size = std::max(size, std::abs(model_run(q, k)));
      }
    EXPECT_GT(size, 1e-3);
    EXPECT_LT(gap, 1e-7 * size) << "material_damping " << material;
  }
}

TEST(BareLinearOde, RefusesABaseMotionAndNamesTheBeam) {
  auto a = test::assemble_named("TranslationY");
  try {
    bare_linear_ode(*a.model, a.dae);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("beam"),
                                           ::testing::HasSubstr("prescribed motion")));
  }
}

}  // namespace
}  // namespace flexframe
