// The modal DynBeam (components/modal.hpp): Craig–Bampton with frame_b's six static modes and n
// normal modes with frame_b held. Checked against the full FE beam it reduces: statics exactly,
// frequencies from above (Rayleigh–Ritz), the tip history under the thesis's step load.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "components/dyn_beam.hpp"
#include "components/modal.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

const char* const kTip[] = {"beam.u_b[1]",     "beam.u_b[2]",     "beam.u_b[3]",
                            "beam.theta_b[1]", "beam.theta_b[2]", "beam.theta_b[3]"};

TEST(ModalBeam, StaticDeflectionIsTheFullBeams) {
  // the interior's static response to frame_b's displacement is a static mode, so under loads
  // at frame_b alone the reduced statics are the full beam's, exactly; left: Newton's tolerance
  // (1e-10 backward error on a well-conditioned system) and rounding
  for (double port : {0.0, 1.0}) {
    const test::Params full{{"nelm", 40.0}, {"exact_port", port}};
    test::Params modal = full;
    modal.emplace_back("modes", 6.0);
    const auto a = test::assemble_named("ForceXZTorqueXZ", full);
    const auto b = test::assemble_named("ForceXZTorqueXZ", modal);
    const StaticResult sa = solve_static(a.dae), sb = solve_static(b.dae);
    for (const char* name : kTip) {
      const double x = sa.y[a.dae.find(name)], y = sb.y[b.dae.find(name)];
      EXPECT_NEAR(y, x, 1e-9 * std::abs(x) + 1e-15) << name << ", exact_port " << port;
    }
    const double t = sa.y[a.dae.find("beam.frame_a.t[3]")];
    EXPECT_NEAR(sb.y[b.dae.find("beam.frame_a.t[3]")], t, 1e-9 * std::abs(t));
  }
}

/// Frequencies [Hz] of K·x = ω²·M·x, ascending.
Eigen::VectorXd frequencies(const SparseMatrixd& k, const SparseMatrixd& m) {
  const Eigen::MatrixXd kd(k), md(m);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kd, md);
  return eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2.0 * M_PI);
}

TEST(ModalBeam, FrequenciesApproachTheFullBeamsFromAbove) {
  // The reduced K and M are the full ones on the subspace of the basis: Rayleigh–Ritz, so each
  // reduced frequency lies above the full beam's of the same rank and falls as modes are added.
  // Six normal modes carry the cantilever's first two bending pairs within 1e-3 (measured: 2
  // modes 4.2e-3, 6 modes 3.6e-4, 12 modes 1.4e-4; the first mode 3.5e-4 with 2 already).
  BeamSpec spec;
  spec.nelm = 40;
  const auto full = beam_data("beam", spec, {});
  const Eigen::VectorXd f_full = frequencies(full->inv.K, full->inv.mff);
  double previous_error = INFINITY;
  for (int modes : {2, 6, 12}) {
    const ModalBasis basis = craig_bampton_basis(*full, modes, "beam");
    const auto reduced = reduce_to_modes(*full, basis, "beam");
    ASSERT_GE(reduced->inv.n, 6 + modes);  // a pair of equal frequencies is kept whole
    const Eigen::VectorXd f = frequencies(reduced->inv.K, reduced->inv.mff);
    double error = 0.0;
    for (int i = 0; i < 4; ++i) {  // the first bending pair in y and z, then the second pair
      EXPECT_GE(f(i), f_full(i) * (1.0 - 1e-12)) << "modes " << modes << ", frequency " << i;
      error = std::max(error, f(i) / f_full(i) - 1.0);
    }
    EXPECT_LE(error, previous_error * (1.0 + 1e-9)) << "modes " << modes;
    if (modes >= 6) {
      EXPECT_LT(error, 1e-3) << "modes " << modes;
    }
    previous_error = error;
  }
}

TEST(ModalBeam, APairOfEqualFrequenciesIsKeptWhole) {
  // A square section bends alike in y and z: the held interior's modes come in pairs of equal
  // frequency, in directions rounding picks. One asked mode keeps the pair, and the reduced
  // beam stays isotropic: its y and z bending frequencies agree (to the eigensolver's rounding).
  BeamSpec spec;
  spec.nelm = 20;
  const auto full = beam_data("beam", spec, {});
  const ModalBasis basis = craig_bampton_basis(*full, 1, "beam");
  ASSERT_EQ(basis.frequencies.size(), 2);
  EXPECT_NEAR(basis.frequencies(1), basis.frequencies(0), 1e-9 * basis.frequencies(0));
  const auto reduced = reduce_to_modes(*full, basis, "beam");
  const Eigen::VectorXd f = frequencies(reduced->inv.K, reduced->inv.mff);
  for (int i = 0; i < 4; i += 2) EXPECT_NEAR(f(i + 1), f(i), 1e-9 * f(i)) << "pair " << i / 2;
  // a rectangle's modes are distinct: one asked, one kept
  spec.section = CrossSection::rectangle(0.05, 0.03);
  EXPECT_EQ(craig_bampton_basis(*beam_data("beam", spec, {}), 1, "beam").frequencies.size(), 1);
}

TEST(ModalBeam, ModalCoordinatesOfAFieldInTheBasisAreExact) {
  BeamSpec spec;
  spec.nelm = 10;
  const auto full = beam_data("beam", spec, {});
  const ModalBasis basis = craig_bampton_basis(*full, 5, "beam");
  ASSERT_EQ(basis.phi.cols(), 6 + 6);  // the fifth normal mode's pair kept whole
  Eigen::VectorXd eta(basis.phi.cols());
  for (Eigen::Index i = 0; i < eta.size(); ++i) eta(i) = 0.01 * (i + 1) * (i % 2 ? -1.0 : 1.0);
  const Eigen::VectorXd q = basis.phi * eta;
  EXPECT_LT((modal_coordinates(*full, basis, q) - eta).norm(), 1e-12 * eta.norm());
  // and frame_b's dofs are η's first six
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(q(full->u_b[k]), eta(k));
    EXPECT_DOUBLE_EQ(q(full->theta_b[k]), eta(3 + k));
  }
  // a field outside the basis keeps its frame_b values exactly (a start's tip is the user's)
  Eigen::VectorXd other(full->inv.n);
  for (int i = 0; i < full->inv.n; ++i) other(i) = std::sin(0.7 * i) * 1e-3;
  const Eigen::VectorXd fit = modal_coordinates(*full, basis, other);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(fit(k), other(full->u_b[k]));
    EXPECT_EQ(fit(3 + k), other(full->theta_b[k]));
  }
}

/// Largest difference of output `name` over two histories, relative to `scale`.
double apart(const test::Trajectory& a, const test::Trajectory& b, const std::string& name,
             double scale) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.t.size(); ++k)
    worst = std::max(worst, std::abs(a(name, k) - b(name, k)));
  return worst / scale;
}

TEST(ModalBeam, TipHistoryFollowsTheFullBeam) {
  // ForceXZTorqueXZ at nelm 40 with strain-rate damping, 0.1 s of the step response. The tip's
  // translation with 6 normal modes (bending pairs up to ~1.4 kHz) and its twist with 12 (the
  // first torsion modes of the held interior lie above the sixth) stay within 1 % of their
  // static values (the bound; measured 1e-4 and 1.5e-3 over 0.2 s).
  const test::Params full{{"nelm", 40.0}, {"material_damping", 1.0}, {"exact_port", 1.0}};
  const auto a = test::assemble_named("ForceXZTorqueXZ", full);
  SolverOptions o = find_model("ForceXZTorqueXZ").defaults;
  o.t_end = 0.1;
  o.dt_out = 1e-3;
  o.rtol = 1e-8;
  const auto ta = test::simulate_into_memory(a.dae, o);
  const StaticResult s = solve_static(a.dae);
  const double u_static =
      std::hypot(s.y[a.dae.find("beam.u_b[2]")], s.y[a.dae.find("beam.u_b[3]")]);
  const double twist_static = std::abs(s.y[a.dae.find("beam.theta_b[1]")]);
  for (int modes : {6, 12}) {
    test::Params modal = full;
    modal.emplace_back("modes", modes);
    const auto b = test::assemble_named("ForceXZTorqueXZ", modal);
    const auto tb = test::simulate_into_memory(b.dae, o);
    ASSERT_EQ(ta.t.size(), tb.t.size());
    for (const char* u : {"beam.u_b[2]", "beam.u_b[3]"})
      EXPECT_LT(apart(ta, tb, u, u_static), 1e-2) << u << ", modes " << modes;
    if (modes >= 12) {
      EXPECT_LT(apart(ta, tb, "beam.theta_b[1]", twist_static), 1e-2);
    }
  }
}

TEST(ModalBeam, StatesAreTheModalCoordinatesAndBadCountsAreNamed) {
  const auto b = test::assemble_named("ForceXZTorqueXZ", {{"modes", 4.0}});
  EXPECT_EQ(b.dae.structure().states.size(), 2u * (6 + 4));
  EXPECT_GE(b.dae.find("beam.q[10]"), 0);
  EXPECT_LT(b.dae.try_find("beam.q[11]"), 0);
  // the 5-element beam has 30 dofs: at most 24 normal modes besides frame_b's six
  try {
    test::assemble_named("ForceXZTorqueXZ", {{"modes", 25.0}});
    FAIL() << "25 modes of 24 accepted";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("beam.modes: must be between 1 and 24"), std::string::npos)
        << e.what();
  }
}

TEST(ModalBeam, AStartedFreeBeamStartsFromItsProjection) {
  // FreeBeam starts bent: its full start deformation lies in the span of the static modes
  // (a tip-loaded shape), so the modal beam's starting tip is the full one's
  const auto a = test::assemble_named("FreeBeam");
  const auto b = test::assemble_named("FreeBeam", {{"modes", 3.0}});
  SolverOptions o = find_model("FreeBeam").defaults;
  o.t_end = 1e-4;
  o.dt_out = 1e-4;
  const auto ta = test::simulate_into_memory(a.dae, o);
  const auto tb = test::simulate_into_memory(b.dae, o);
  for (const char* name : kTip)
    EXPECT_NEAR(tb(name, 0), ta(name, 0), 1e-9 * (1e-3 + std::abs(ta(name, 0)))) << name;
}

}  // namespace
}  // namespace flexframe
