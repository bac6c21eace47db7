// The assembler's reduce stage (flexframe/core/assembler.hpp): what it removes, and that the
// solvers' smaller system is the same physical system as the full one, in motion with damping on
// and at rest, with every removed equation holding exactly in the outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "flexframe/components/fixed.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

test::Assembled assemble_full(const std::string& name, const test::Params& sets = {}) {
  const ModelSpec& spec = find_model(name);
  auto model = build_model(spec, resolve_params(spec, sets));
  AssembleOptions options;
  options.reduce = false;
  Dae dae = assemble(*model, spec.name, options);
  return {std::move(model), std::move(dae)};
}

TEST(Reduction, RemovesTheSourcesPotentialsTheOpenFlowsAndTheTwoFrameNodesFlows) {
  // ForceXZTorqueXZ: an open World, a clamp holding the beam's frame_a, the loads at frame_b.
  // Constants: the World's and the clamp's 24 potentials each (their kinematic equations each
  // read one unknown) and the open World frame's 6 flows (a one-frame node: Σ f = f = 0).
  // Aliases: the clamp's 6 flows, −(the beam's frame_a flows). Assignments: each load's 6 flows
  // (f + T·F(t) = 0, unit coefficient) and its power (P − f·v = 0), and the beam's 6 tip flows
  // from frame_b's node of 3 frames (f_beam = −(f_force + f_torque)). The beam keeps its rows.
  const auto a = test::assemble_named("ForceXZTorqueXZ");
  const auto& r = a.dae.structure().reduction;
  EXPECT_TRUE(r.enabled);
  EXPECT_EQ(r.constants, 2 * 24 + 6);
  EXPECT_EQ(r.aliases, 6);
  EXPECT_EQ(r.assignments, 2 * (6 + 1) + 6);
  EXPECT_EQ(a.dae.size(), a.dae.full_size() - 60 - 20);
  EXPECT_EQ(r.unknowns, a.dae.size());
  EXPECT_EQ(static_cast<int>(a.dae.equation_names().size()), a.dae.size());
  auto kept = [&](const std::string& v) { return a.dae.solver_index(a.dae.find(v)) >= 0; };
  for (const char* removed :
       {"world.frame_b.r_0[2]", "world.frame_b.f[1]", "clamp.frame_b.z[3]", "beam.frame_a.R.T[2,2]",
        "clamp.frame_b.t[3]", "force.frame_b.f[1]", "torque.frame_b.t[3]", "force.power",
        "beam.frame_b.f[1]", "beam.frame_b.t[2]"})
    EXPECT_FALSE(kept(removed)) << removed;
  for (const char* left : {"beam.q[1]", "beam.qd[30]", "beam.frame_a.f[2]", "beam.frame_b.a_0[2]",
                           "beam.frame_b.R.T[1,1]", "beam.E_el"})
    EXPECT_TRUE(kept(left)) << left;
  // what is left keeps its order and names
  for (int i = 0; i < a.dae.size(); ++i)
    ASSERT_EQ(a.dae.variable_names()[i], a.dae.full_variable_names()[a.dae.full_index(i)]);
  const auto full = assemble_full("ForceXZTorqueXZ");
  EXPECT_EQ(full.dae.size(), full.dae.full_size());
  EXPECT_FALSE(full.dae.structure().reduction.enabled);
  EXPECT_EQ(full.dae.full_size(), a.dae.full_size());
}

/// Largest difference over the history of any output of two runs of one model, relative to the
/// peak of the vector it is a component of (beam.frame_b.a_0[1] against the peak of any
/// component of beam.frame_b.a_0: the small axial component of a mostly transverse
/// acceleration has no accuracy of its own), and at least `floor`, for vectors that stay near
/// zero.
/// Only outputs with `derivative_level` as given are compared (levels of the full Dae `full`).
double history_mismatch(const test::Trajectory& a, const test::Trajectory& b, const Dae& full,
                        bool derivative_level, double floor, std::string& worst_name) {
  const Dae& dae = *a.dae;
  const auto& names = dae.output_names();
  std::map<std::string, double> vector_peak;
  auto vector_of = [](const std::string& n) { return n.substr(0, n.rfind('[')); };
  std::vector<double> diff(names.size(), 0.0);
  for (std::size_t c = 0; c < names.size(); ++c) {
    const int v = dae.output_variables()[c];
    double& peak = vector_peak[vector_of(names[c])];
    peak = std::max(peak, floor);
    for (std::size_t k = 0; k < a.t.size(); ++k) {
      peak = std::max(peak, std::abs(b.y[k][v]));
      diff[c] = std::max(diff[c], std::abs(a.y[k][v] - b.y[k][v]));
    }
  }
  double worst = 0.0;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (full.derivative_level()[dae.output_variables()[c]] != derivative_level) continue;
    const double relative = diff[c] / vector_peak[vector_of(names[c])];
    if (relative > worst) {
      worst = relative;
      worst_name = names[c];
    }
  }
  return worst;
}

TEST(Reduction, ReducedAndFullHistoriesAgreeWithDampingOn) {
  // The two systems are the same equations less exact substitutions, so their histories differ
  // only by the integrator's error, which rtol 1e-11 keeps below 1e-9 of each output's peak
  // (IDA's global error is a few times rtol on these short runs). Every output is compared:
  // states, poses, accelerations and cut flows. The beam models carry material damping, so
  // the damping path through frame_a's motion is in the comparison.
  struct Case {
    const char* model;
    test::Params sets;
    double t_end;
  };
  const Case cases[] = {
      {"ForceXZTorqueXZ", {{"material_damping", 1.0}, {"zeta", 0.05}}, 0.02},
      {"TwoBeamsAndBody", {}, 0.05},
      {"PendulumChain", {}, 0.5},
  };
  for (const Case& c : cases) {
    const auto reduced = test::assemble_named(c.model, c.sets);
    const auto full = assemble_full(c.model, c.sets);
    ASSERT_LT(reduced.dae.size(), full.dae.size()) << c.model;
    SolverOptions o = find_model(c.model).defaults;
    o.t_end = c.t_end;
    o.dt_out = c.t_end / 50;
    o.rtol = 1e-11;
    o.atol = 1e-13;
    const auto tr = test::simulate_into_memory(reduced.dae, o);
    const auto tf = test::simulate_into_memory(full.dae, o);
    ASSERT_EQ(tr.t.size(), tf.t.size()) << c.model;
    std::string worst;
    // floor 1e-6: a vector that stays below it (a cut torque of 1e-12 N·m) is compared
    // absolutely, at 1e-15 of the units, not relative to its own rounding noise
    EXPECT_LE(history_mismatch(tr, tf, full.dae, false, 1e-6, worst), 1e-9)
        << c.model << ": " << worst;
    // Accelerations and cut flows follow from the states through M⁻¹·K, which magnifies a
    // state's error by up to (ω_max/ω_1)² — 1.8e5 for a 5-element beam (17.5 kHz over 41 Hz) —
    // so they get 100× the states' bound (measured 6.2e-9, TwoBeamsAndBody's beam1.frame_b.z)
    EXPECT_LE(history_mismatch(tr, tf, full.dae, true, 1e-6, worst), 1e-7)
        << c.model << ": " << worst;
  }
}

TEST(Reduction, OutputsSatisfyTheRemovedEquationsExactly) {
  const auto a = test::assemble_named("ForceXZTorqueXZ");
  SolverOptions o = find_model("ForceXZTorqueXZ").defaults;
  o.t_end = 0.01;
  o.dt_out = 1e-3;
  const auto tr = test::simulate_into_memory(a.dae, o);
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    for (int i = 1; i <= 3; ++i) {
      const std::string j = "[" + std::to_string(i) + "]";
      // the open World frame carries no load; the clamp takes the beam's frame_a load, reversed
      EXPECT_EQ(tr("world.frame_b.f" + j, k), 0.0);
      EXPECT_EQ(tr("clamp.frame_b.f" + j, k), -tr("beam.frame_a.f" + j, k));
      EXPECT_EQ(tr("clamp.frame_b.t" + j, k), -tr("beam.frame_a.t" + j, k));
      // the clamp holds frame_a at the origin, at rest, in world orientation
      EXPECT_EQ(tr("beam.frame_a.r_0" + j, k), 0.0);
      EXPECT_EQ(tr("beam.frame_a.a_0" + j, k), 0.0);
      EXPECT_EQ(tr("beam.frame_a.R.T[" + std::to_string(i) + "," + std::to_string(i) + "]", k),
                1.0);
      EXPECT_EQ(tr.yp[k][a.dae.find("clamp.frame_b.f" + j)],
                -tr.yp[k][a.dae.find("beam.frame_a.f" + j)]);
      // an assigned zero is +0 (a CSV shows "0", not "-0"): the force's torque, the torque's force
      EXPECT_FALSE(std::signbit(tr("force.frame_b.t" + j, k)));
      EXPECT_FALSE(std::signbit(tr("torque.frame_b.f" + j, k)));
      // the tip's node assigns the beam's flows: −(force + torque), summed in the node's order
      for (const char* flow : {".f", ".t"})
        EXPECT_EQ(tr(std::string("beam.frame_b") + flow + j, k),
                  -(tr(std::string("force.frame_b") + flow + j, k) +
                    tr(std::string("torque.frame_b") + flow + j, k)));
    }
}

TEST(Reduction, AnAssignedUnknownsDerivativeIsItsRate) {
  // TranslationY: the prismatic's frame_b (the beam's frame_a) is assigned, r_0[2] = s(t) with
  // s = 0.1·sin(2π·10·t), and its velocity v_0[2] = ṡ(t) is assigned too, exactly. expand()'s
  // y' of r_0[2] is a forward difference over δ = 1e-7 s: off by δ·|s̈|/2 ≤ 2e-5 m/s of a
  // 6.3 m/s peak; 1e-5 of the peak leaves margin
  const auto a = test::assemble_named("TranslationY");
  ASSERT_LT(a.dae.solver_index(a.dae.find("beam.frame_a.r_0[2]")), 0) << "assigned";
  SolverOptions o = find_model("TranslationY").defaults;
  o.t_end = 0.05;
  o.dt_out = 1e-3;
  const auto tr = test::simulate_into_memory(a.dae, o);
  const double peak = 0.1 * 2.0 * M_PI * 10.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double rate = tr.yp[k][a.dae.find("beam.frame_a.r_0[2]")];
    EXPECT_NEAR(rate, tr("beam.frame_a.v_0[2]", k), 1e-5 * peak) << "t = " << tr.t[k];
    EXPECT_NEAR(tr("beam.frame_a.v_0[2]", k), peak * std::cos(2.0 * M_PI * 10.0 * tr.t[k]),
                1e-12 * peak);
  }
}

TEST(Reduction, TheFillStaysLinearAlongAChainOfJoints) {
  // link k's orientation depends on φ_1 … φ_k: assigned all the way down, every row reading it
  // would read them all (O(n²) Jacobian entries). The reduce stage keeps an unknown whose
  // assignment would depend on more than 16 of the solver's, which restarts the chain: doubling
  // the chain doubles the entries, up to the two chains' ends (10 % margin)
  const auto n40 = test::assemble_named("PendulumChain", {{"n", 40.0}});
  const auto n80 = test::assemble_named("PendulumChain", {{"n", 80.0}});
  EXPECT_GT(n40.dae.structure().reduction.assignments, 40 * 10);
  EXPECT_LE(static_cast<double>(n80.dae.nnz()), 2.2 * n40.dae.nnz());
  EXPECT_LE(static_cast<double>(n80.dae.size()), 2.2 * n40.dae.size());
}

TEST(Reduction, StaticEquilibriumIsTheFullSystems) {
  // the same equations: Newton converges to the same point to its tolerance (1e-10 on the
  // residual, a well-conditioned system: 1e-10 of the deflection)
  for (const char* model : {"ForceXZTorqueXZ", "PendulumChain"}) {
    const auto reduced = test::assemble_named(model);
    const auto full = assemble_full(model);
    const StaticResult sr = solve_static(reduced.dae), sf = solve_static(full.dae);
    ASSERT_EQ(sr.y.size(), sf.y.size());
    double worst = 0.0, scale = 1e-6;
    for (std::size_t i = 0; i < sr.y.size(); ++i) {
      worst = std::max(worst, std::abs(sr.y[i] - sf.y[i]));
      scale = std::max(scale, std::abs(sf.y[i]));
    }
    EXPECT_LE(worst, 1e-9 * scale) << model;
  }
}

TEST(Reduction, AWorldAloneLeavesNothingToSolveAndStillRunsAndSettles) {
  // the World's 24 potentials are constants and its open frame's 6 flows are zero: the solvers
  // get an empty system, and the outputs still carry the 30 unknowns
  Model m;
  m.add<World>("world");
  const Dae dae = assemble(m, "world only");
  EXPECT_EQ(dae.size(), 0);
  EXPECT_EQ(dae.full_size(), 30);
  SolverOptions o;
  o.t_end = 0.1;
  o.dt_out = 0.05;
  std::vector<double> times;
  const SolverStats stats = simulate(dae, o, [&](double t, const double* y, const double* yp) {
    times.push_back(t);
    EXPECT_EQ(y[dae.find("world.frame_b.R.T[2,2]")], 1.0);
    EXPECT_EQ(y[dae.find("world.frame_b.r_0[1]")], 0.0);
    EXPECT_EQ(yp[dae.find("world.frame_b.f[3]")], 0.0);
  });
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.05, 0.1}));
  EXPECT_EQ(stats.outputs, 3);
  const StaticResult s = solve_static(dae);
  ASSERT_EQ(static_cast<int>(s.y.size()), 30);
  EXPECT_EQ(s.y[dae.find("world.frame_b.R.T[3,3]")], 1.0);
}

TEST(Reduction, ReversedModelsStayBitIdentical) {
  // the reduction decides by the canonical order (components by name), never by the order of
  // connect(): the Reversed variant's whole history is the forward one's to the last bit
  for (const char* name : {"ForceXZTorqueXZ", "TranslationY"}) {
    const auto a = test::assemble_named(name);
    const auto b = test::assemble_named(std::string(name) + "Reversed");
    ASSERT_EQ(a.dae.variable_names(), b.dae.variable_names()) << name;
    SolverOptions o = find_model(name).defaults;
    o.t_end = 0.01;
    const auto ta = test::simulate_into_memory(a.dae, o);
    const auto tb = test::simulate_into_memory(b.dae, o);
    ASSERT_EQ(ta.t.size(), tb.t.size()) << name;
    for (std::size_t k = 0; k < ta.t.size(); ++k)
      for (std::size_t c = 0; c < a.dae.output_names().size(); ++c) {
        const std::string& n = a.dae.output_names()[c];
        ASSERT_EQ(ta(n, k), tb(n, k)) << name << ": " << n << " at t = " << ta.t[k];
      }
  }
}

}  // namespace
}  // namespace flexframe
