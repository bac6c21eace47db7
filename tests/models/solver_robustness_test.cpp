// Scenes of the kind that stopped the solver (issue 7: a four-beam chain under a ramped tip
// torque stopped with IDA_ERR_FAIL at h = 1.9e-9), and that must run.
//
// IDA's Newton convergence test weighs every unknown by its error weight. With the algebraic
// unknowns weighted zero (atol = 1e30), the corrector could accept iterates whose node poses and
// velocities had not converged. Now those at position and velocity level are weighted against
// their nominal size (solver/ida_solver.cpp, weights_cb), while those at derivative level
// (accelerations, flows: Dae::derivative_level) stay out of the test as y' does; weighting them
// too stopped step-loaded beams at their first step (the second test below). IDASetSuppressAlg
// keeps every algebraic unknown out of the local error test. The exact load is not on
// record: the torque-ramp scene (1000 N·m about x and z in 0.1 s) also ran with the zero weights,
// so it guards the weights against regressions rather than reproducing the old failure.
#include <gtest/gtest.h>

#include <tuple>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/core/assembler.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

/// Four thesis beams (0.25 m, 5 elements each) end to end from a clamp, a world torque about x and
/// z ramped from 0 to `torque` in 0.1 s at the tip.
std::unique_ptr<Model> four_beams_under_a_torque_ramp(double torque) {
  auto m = std::make_unique<Model>();
  m->add<World>("world", World::Params{Vec3d::Zero()});
  const Frame* previous = &m->add<Fixed>("clamp").frame_b;
  for (int i = 1; i <= 4; ++i) {
    DynBeam::Params p;
    p.beam.L = 0.25;
    p.beam.nelm = 5;
    p.damping = RayleighDamping::material(0.02, 41.13);
    auto& beam = m->add<DynBeam>("beam" + std::to_string(i), p);
    m->connect(*previous, beam.frame_a);
    previous = &beam.frame_b;
  }
  const TimeFunction ramp = TimeFunction::ramp(torque, 0.1);
  auto& load = m->add<WorldTorque>("torque", WorldTorque::Params{{ramp, TimeFunction(), ramp}});
  m->connect(*previous, load.frame_b);
  return m;
}

TEST(SolverRobustness, FourBeamChainUnderATorqueRampRunsAtEveryTolerance) {
  const auto m = four_beams_under_a_torque_ramp(1000.0);
  const Dae dae = assemble(*m);
  for (double rtol : {1e-6, 1e-8}) {
    SolverOptions o;
    o.t_end = 0.3;
    o.dt_out = 1e-3;
    o.rtol = rtol;
    o.atol = 1e-10;
    test::Trajectory tr;
    ASSERT_NO_THROW(tr = test::simulate_into_memory(dae, o)) << "rtol " << rtol;
    // and the tip settles where the statics says: a physical answer, not only a finished run
    const std::vector<double> rest = solve_static(dae, StaticOptions{0.3}).y;
    const int tip = dae.find("beam4.frame_b.r_0[2]");
    const double deflection = rest[tip];
    EXPECT_GT(std::abs(deflection), 1e-3);
    // bounded: a damped response overshoots its static deflection by less than 100 %
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      EXPECT_LT(std::abs(tr.y[k][tip]), 2.0 * std::abs(deflection)) << tr.t[k];
  }
}

TEST(SolverRobustness, StepLoadedBeamsStartAtTightTolerances) {
  // a step load at t = 0 sets off every mode of the beam; at the first steps (h ~ 1e-24) an
  // acceleration's Newton error is the states' rounding times 1/h, so testing it against its
  // nominal size stopped these runs with IDA_CONV_FAIL at t ≈ 0 (issue 7's first version of the
  // weights): Beam15 at its defaults, the thesis beam at nelm 8 and rtol 1e-10
  for (const auto& [name, sets, rtol] :
       {std::tuple<const char*, test::Params, double>{"Beam15", {}, 1e-7},
        std::tuple<const char*, test::Params, double>{"ForceXZTorqueXZ", {{"nelm", 8}}, 1e-10}}) {
    auto a = test::assemble_named(name, sets);
    SolverOptions o;
    o.t_end = 2e-3;
    o.dt_out = 1e-3;
    o.rtol = rtol;
    o.atol = 1e-2 * rtol;
    EXPECT_NO_THROW(test::simulate_into_memory(a.dae, o)) << name;
  }
}

/// A per-unknown flag of the solver's numbering (Dae::derivative_level, Dae::leaf), looked up
/// by name; fails the test if the reduction removed the unknown.
bool solver_flag(const Dae& dae, const std::vector<bool>& flags, const std::string& v) {
  const int i = dae.solver_index(dae.find(v));
  EXPECT_GE(i, 0) << v << " should be left to the solver";
  return i >= 0 && flags[i];
}

TEST(SolverRobustness, DerivativeLevelIsWhatDependsOnADerivative) {
  auto a = test::assemble_named("ForceXZTorqueXZ");
  auto level = [&](const std::string& v) {
    return solver_flag(a.dae, a.dae.derivative_level(), v);
  };
  // poses and velocities follow from the states; accelerations and cut flows from their rates
  EXPECT_FALSE(level("beam.frame_b.r_0[2]"));
  EXPECT_FALSE(level("beam.frame_b.v_0[2]"));
  EXPECT_FALSE(level("beam.frame_b.w[3]"));
  EXPECT_FALSE(level("beam.E_kin"));
  EXPECT_TRUE(level("beam.frame_b.a_0[2]"));
  EXPECT_TRUE(level("beam.frame_b.z[3]"));
  EXPECT_TRUE(level("beam.frame_a.f[2]"));  // the clamp's reaction carries the inertia
  EXPECT_TRUE(level("beam.frame_a.t[3]"));
  EXPECT_FALSE(level("beam.q[2]"));  // a state is never derivative-level
}

TEST(SolverRobustness, LeavesAreTheUnknownsNothingElseReads) {
  auto a = test::assemble_named("ForceXZTorqueXZ");
  auto leaf = [&](const std::string& v) { return solver_flag(a.dae, a.dae.leaf(), v); };
  // outputs no equation of the solver's but their own reads: the beam's energies, and the tip's
  // acceleration and velocity (the loads read the tip's pose; their power, which reads the
  // velocity, is an assignment outside the solver's system)
  EXPECT_TRUE(leaf("beam.E_el"));
  EXPECT_TRUE(leaf("beam.E_kin"));
  EXPECT_TRUE(leaf("beam.frame_b.a_0[2]"));
  EXPECT_TRUE(leaf("beam.frame_b.v_0[2]"));
  // the clamp's reaction: the beam's frame_a balance gives it, and the clamp, whose flows are
  // its aliases, has no equation on them
  EXPECT_TRUE(leaf("beam.frame_a.f[2]"));
  // what the dynamics reads: a state, the tip's orientation (the loads are resolved in it, and
  // the beam reads the loads through the assigned tip flows)
  EXPECT_FALSE(leaf("beam.q[2]"));
  EXPECT_FALSE(leaf("beam.frame_b.R.T[1,1]"));
  // assigned: not the solver's at all
  for (const char* assigned : {"force.power", "beam.frame_b.f[2]"})
    EXPECT_LT(a.dae.solver_index(a.dae.find(assigned)), 0) << assigned;
}

}  // namespace
}  // namespace flexframe
