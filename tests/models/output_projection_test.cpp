// The output projection (solver/newton.cpp, AlgebraicSolve) makes every output consistent: the
// algebraic unknowns and the states' y' solve F = 0 at IDA's interpolated states. Its cost is
// work counted by SolverStats, not time, so it is tested here as a count.
//
// Before the projection learned its rounding floor (issue 8), a 40-element beam's frame_b
// angular-acceleration rows stalled above the target: rounding in K·q over a small modal mass
// moves q̈ by more than 1e-3·rtol allows, the simplified Newton stopped halving, and the output
// fell back to a full Newton with fresh AD Jacobians and KLU factorisations: 692 Newton matrices
// and 3834 residuals for 1001 outputs of the scene below (nelm 40).
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

TEST(OutputProjection, NeedsFewNewtonMatricesAndAboutTwoResidualsPerOutput) {
  for (double nelm : {20.0, 40.0}) {
    auto a = test::assemble_named("ForceXZTorqueXZ",
                                  {{"nelm", nelm}, {"material_damping", 1.0}, {"zeta", 0.012921}});
    SolverOptions o;
    o.t_end = 0.1;
    o.dt_out = 1e-4;
    o.rtol = 1e-6;
    o.atol = 1e-10;
    const test::Trajectory tr = test::simulate_into_memory(a.dae, o);
    const double outputs = tr.stats.outputs;
    ASSERT_GT(outputs, 1000.0);
    // One residual at the interpolated point and one after each simplified step: two steps from
    // IDA's interpolant (backward error ~rtol) to the target 1e-3·rtol, at a contraction of
    // about 1e-2, and a third where the floor stops the iteration (measured 2.7 and 3.2).
    EXPECT_LE(tr.stats.output_residual_evals, 3.4 * outputs) << "nelm " << nelm;
    // A fresh Newton matrix (two AD Jacobians and a factorisation) only when the old one no
    // longer contracts down to the floor: measured 38 and 298 per 1001 outputs on the full
    // system, 38 and 344 on the reduced one (its rounding differs, and so the floor's stalls:
    // 116 against 112 at nelm 30, 504 against 462 at nelm 50); 74 and 692 before the floor was
    // learned.
    EXPECT_LE(tr.stats.output_jacobian_evals, 0.4 * outputs) << "nelm " << nelm;
  }
}

}  // namespace
}  // namespace flexframe
