// A beam's node outputs (FlexibleBody's derived outputs, what `flexframe view` draws) against the
// closed-form cantilever under a tip force: Euler–Bernoulli elements are exact at the nodes for a
// point load, so every node's deflection and slope must be the closed form's, for the full beam,
// its modal and quasi-static reductions and the massless StiffBeam, and resolved in world when
// the beam is turned.
#include <gtest/gtest.h>

#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_rotation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/stiff_beam.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/math.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/solver/ida_solver.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLoad = 200.0;  // [N] along world y at the tip

enum class Kind { kFull, kModal, kAllModes, kQuasiStatic, kStiff, kSegments };

struct Cantilever {
  Model m;
  BeamSpec spec;
  std::string beam = "beam";
};

/// The axis the clamp turns the beam about: oblique, so that every world component differs
/// from the beam frame's.
const Vec3d kAxis = Vec3d(1, 2, 3).normalized();

/// A cantilever of 4 elements clamped at (0.3, −0.2, 0.1), turned by `angle` about kAxis, the
/// load at frame_b, no gravity.
void build(Cantilever& c, Kind kind, double angle) {
  c.spec.L = 1.2;
  c.spec.nelm = 4;
  auto& world = c.m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& turn =
      c.m.add<FixedRotation>("turn", FixedRotation::Params{Vec3d(0.3, -0.2, 0.1), kAxis, angle});
  c.m.connect(world.frame_b, turn.frame_a);
  Frame* tip = nullptr;
  if (kind == Kind::kStiff) {
    StiffBeam::Params p;
    p.beam = c.spec;
    auto& b = c.m.add<StiffBeam>("beam", p);
    c.m.connect(turn.frame_b, b.frame_a);
    tip = &b.frame_b;
  } else {
    DynBeam::Params p;
    p.beam = c.spec;
    if (kind == Kind::kSegments) {  // two segments of 2 elements: the same beam statically
      p.beam.nelm = 2;
      p.segments = 2;
    }
    if (kind == Kind::kModal) p.modes = 3;
    if (kind == Kind::kAllModes) p.modes = 6 * p.beam.nelm - 6;
    if (kind == Kind::kQuasiStatic) p.quasi_static = true;
    p.damping.alpha2 = 1e-4;  // the static solve settles faster
    auto& b = c.m.add<DynBeam>("beam", p);
    c.m.connect(turn.frame_b, b.frame_a);
    tip = &b.frame_b;
  }
  auto& force = c.m.add<WorldForce>(
      "force", WorldForce::Params{{TimeFunction::constant(0.0), TimeFunction::constant(kLoad),
                                   TimeFunction::constant(0.0)}});
  c.m.connect(*tip, force.frame_b);
}

/// The full and derived outputs at the static equilibrium, by name.
struct Solution {
  const Dae& dae;
  std::vector<double> y, derived;
  double operator()(const std::string& name) const {
    const auto& d = dae.derived_names();
    for (std::size_t k = 0; k < d.size(); ++k)
      if (d[k] == name) return derived[k];
    return y[static_cast<std::size_t>(dae.find(name))];
  }
};

void check(Kind kind, double angle) {
  Cantilever c;
  build(c, kind, angle);
  const Dae dae = assemble(c.m);
  const StaticResult s = solve_static(dae);
  Solution sol{dae, std::vector<double>(s.y.data(), s.y.data() + s.y.size()),
               std::vector<double>(dae.derived_names().size())};
  Dae::Workspace ws = dae.make_workspace();
  dae.derived_outputs(sol.y.data(), sol.derived.data(), ws);
  // in the turned beam's frame (T = R_rel: world -> beam, FixedRotation) the load along world y
  // has an axial part N, which stretches, and P_y, P_z, which bend about z and y
  const Mat3d T = planar_rotation<double>(kAxis, angle);
  const Vec3d F = T * Vec3d(0, kLoad, 0);
  const double EIz = c.spec.E * c.spec.section.I_z, EIy = c.spec.E * c.spec.section.I_y;
  const double EA = c.spec.E * c.spec.section.A, L = c.spec.L;
  const Vec3d origin(0.3, -0.2, 0.1);
  const int nodes = 5;
  for (int k = 0; k < nodes; ++k) {
    const double x = L * k / (nodes - 1);
    const double bend = x * x * (3 * L - x) / 6, turn = x * (2 * L - x) / 2;
    const Vec3d u_b(F(0) * x / EA, F(1) * bend / EIz, F(2) * bend / EIy);  // in the beam frame
    const Vec3d th_b(0.0, -F(2) * turn / EIy, F(1) * turn / EIz);
    std::string node = "beam.node[" + std::to_string(k + 1) + "].";
    if (kind == Kind::kSegments)  // nodes 1..3 of each segment; the second starts at x = L/2
      node = k <= 2 ? "beam.segment[1].node[" + std::to_string(k + 1) + "]."
                    : "beam.segment[2].node[" + std::to_string(k - 1) + "].";
    // 1e-8 of the tip deflection: the static solve's tolerance. A chain of two segments is
    // geometrically exact to second order instead: its second segment, turned by the first's
    // slope θ ≈ 4 mrad, shortens its projection by (L/2)·θ²/2 ≈ 5e-6 m, 1.5e-3 of the tip's
    const double tip = kLoad * L * L * L / (3 * EIz);
    const double tol = (kind == Kind::kSegments ? 3e-3 : 1e-8) * tip;
    const Vec3d r = origin + T.transpose() * (Vec3d(x, 0, 0) + u_b);
    const Vec3d u = T.transpose() * u_b, th = T.transpose() * th_b;
    for (int i = 0; i < 3; ++i) {
      const std::string at = "[" + std::to_string(i + 1) + "]";
      EXPECT_NEAR(sol(node + "r_0" + at), r(i), tol) << node << "r_0" << at;
      if (kind != Kind::kSegments || k <= 2) {  // segment 2's are relative to its own frame_a
        EXPECT_NEAR(sol(node + "u_0" + at), u(i), tol) << node << "u_0" << at;
        EXPECT_NEAR(sol(node + "theta_0" + at), th(i), tol / L) << node << "theta_0" << at;
      }
    }
  }
  // the tip node is frame_b
  const std::string tip = kind == Kind::kSegments ? "beam.segment[2].node[3]." : "beam.node[5].";
  for (int i = 1; i <= 3; ++i)
    EXPECT_NEAR(sol(tip + "r_0[" + std::to_string(i) + "]"),
                sol("beam.frame_b.r_0[" + std::to_string(i) + "]"), 1e-12);
}

TEST(NodeOutputs, TheFullBeamsNodesLieOnTheClosedFormCantilever) {
  check(Kind::kFull, 0.0);
}
TEST(NodeOutputs, TurnedTheyAreResolvedInWorld) {
  check(Kind::kFull, kPi / 6);
}
TEST(NodeOutputs, AModalBeamsNodesFollowItsModes) {
  check(Kind::kModal, kPi / 6);
}
TEST(NodeOutputs, AQuasiStaticBeamsCondensedDofsFollowTheRest) {
  check(Kind::kQuasiStatic, kPi / 6);
}
TEST(NodeOutputs, AStiffBeamsInteriorFollowsItsEnds) {
  check(Kind::kStiff, kPi / 6);
}
TEST(NodeOutputs, SegmentsNameTheirNodesEach) {
  check(Kind::kSegments, 0.0);
}

TEST(NodeOutputs, AModalBeamWithEveryModeMovesItsNodesAsTheFullBeam) {
  // with all 6·nelm modes (six static, the rest normal) the basis spans every dof: the same
  // motion, so the interior nodes' normal-mode part is checked too, not only the statics
  auto end_state = [](Kind kind) {
    Cantilever c;
    build(c, kind, 0.4);
    const Dae dae = assemble(c.m);
    SolverOptions o;
    o.t_end = 0.002;  // the load's step sets the first modes moving: 0.2 of a period of mode 1
    o.dt_out = 0.002;
    o.rtol = 1e-10;
    o.atol = 1e-12;
    std::vector<double> last(dae.derived_names().size());
    Dae::Workspace ws = dae.make_workspace();
    simulate(dae, o, [&](double, const double* y, const double*) {
      dae.derived_outputs(y, last.data(), ws);
    });
    return std::make_pair(dae.derived_names(), last);
  };
  const auto full = end_state(Kind::kFull), modal = end_state(Kind::kAllModes);
  ASSERT_EQ(full.first, modal.first);
  double peak = 0.0;
  for (std::size_t k = 0; k < full.second.size(); ++k)
    if (full.first[k].find("u_0") != std::string::npos)
      peak = std::max(peak, std::abs(full.second[k]));
  ASSERT_GT(peak, 1e-6);
  // 1e-6 of the largest displacement: both runs at rtol 1e-10 over a few hundred steps
  for (std::size_t k = 0; k < full.second.size(); ++k) {
    if (full.first[k].find("u_0") == std::string::npos) continue;
    EXPECT_NEAR(modal.second[k], full.second[k], 1e-6 * peak) << full.first[k];
  }
}

TEST(NodeOutputs, AreInTheResultsAndCostNothingWhileSolving) {
  Cantilever c;
  build(c, Kind::kFull, 0.0);
  const Dae dae = assemble(c.m);
  // derived: not unknowns of the DAE
  EXPECT_EQ(dae.try_find("beam.node[2].r_0[1]"), -1);
  ASSERT_EQ(dae.derived_names().size(), 5u * 9u + 2u);
  EXPECT_EQ(dae.derived_names().front(), "beam.node[1].r_0[1]");
  EXPECT_EQ(dae.derived_names().back(), "beam.shape.width");
  // written like any output, chosen by the same patterns
  const OutputSelection sel = select_outputs(dae, {"beam.node[5].r_0[*]", "beam.frame_b.r_0[2]"});
  EXPECT_TRUE(sel.derived);
  ASSERT_EQ(sel.names.size(), 4u);
  const std::string path = ::testing::TempDir() + "node_outputs.csv";
  {
    auto out = open_results(dae, path, sel);
    SolverOptions o;
    o.t_end = 0.002;
    o.dt_out = 0.001;
    simulate(dae, o, out->output());
    out->commit();
  }
  const ResultTable t = read_results(path);
  ASSERT_EQ(t.rows(), 3u);
  // beam.node[5].r_0[2] is frame_b's y at every row
  for (std::size_t r = 0; r < t.rows(); ++r)
    EXPECT_NEAR(t.columns[static_cast<std::size_t>(t.find("beam.node[5].r_0[2]"))][r],
                t.columns[static_cast<std::size_t>(t.find("beam.frame_b.r_0[2]"))][r], 1e-12);
}

}  // namespace
}  // namespace flexframe
