// The modal DynBeam (flexframe/components/modal.hpp): Craig–Bampton with frame_b's six static modes
// and n normal modes with frame_b held. Checked against the full FE beam it reduces: statics
// exactly, frequencies from above (Rayleigh–Ritz), the tip history under the thesis's step load.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/modal.hpp"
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

/// FreeBeam's starting tip with `reduction` equals the full beam's (to 1e-9 of it, 1e-12 m).
void expect_the_full_start(const test::Params& reduction) {
  const auto a = test::assemble_named("FreeBeam");
  const auto b = test::assemble_named("FreeBeam", reduction);
  SolverOptions o = find_model("FreeBeam").defaults;
  o.t_end = 1e-4;
  o.dt_out = 1e-4;
  const auto ta = test::simulate_into_memory(a.dae, o);
  const auto tb = test::simulate_into_memory(b.dae, o);
  for (const char* name : kTip)
    EXPECT_NEAR(tb(name, 0), ta(name, 0), 1e-9 * (1e-3 + std::abs(ta(name, 0)))) << name;
}

TEST(ModalBeam, AStartedFreeBeamStartsFromItsProjection) {
  // FreeBeam starts bent: its full start deformation lies in the span of the static modes
  // (a tip-loaded shape), so the modal beam's starting tip is the full one's
  expect_the_full_start({{"modes", 3.0}});
}

TEST(ModalBeam, FMaxKeepsEveryNormalModeUpToIt) {
  // the held interior's frequencies from a basis of many modes; f_max keeps exactly those
  // at or below it (3000 Hz lies between the 11th, 2854 Hz, and the 12th, 3492 Hz, at nelm 40)
  BeamSpec spec;
  spec.nelm = 40;
  const auto full = beam_data("beam", spec, {});
  const Eigen::VectorXd all = craig_bampton_basis(*full, 40, "beam").frequencies;
  for (double f_max : {300.0, 3000.0}) {
    ModeSelection s;
    s.f_max = f_max;
    const ModalBasis b = craig_bampton_basis(*full, s, "beam");
    const Eigen::Index kept = b.frequencies.size();
    ASSERT_GT(kept, 0);
    ASSERT_LT(kept, all.size());
    EXPECT_LE(b.frequencies(kept - 1), f_max);
    EXPECT_GT(all(kept), f_max) << "f_max " << f_max;
    EXPECT_EQ(b.phi.cols(), 6 + kept);
  }
  // below the first normal mode: frame_b's six static modes alone
  ModeSelection low;
  low.f_max = 10.0;
  EXPECT_EQ(craig_bampton_basis(*full, low, "beam").phi.cols(), 6);
}

TEST(ModalBeam, AutoIsTheFewestModesMeetingBothCriteria) {
  // the chosen basis meets mode_tol on both estimates; the next smaller one (a pair of equal
  // frequencies counting as one step) misses it on one of them; a looser target keeps fewer
  BeamSpec spec;
  spec.nelm = 20;
  const auto full = beam_data("beam", spec, RayleighDamping::from_ratio(0.11771, 41.13, 712.8));
  const TruncationCheck check(*full);
  Eigen::Index previous = 1 << 30;
  for (double tol : {1e-3, 1e-2, 1e-1}) {
    ModeSelection s;
    s.tol = tol;
    const ModalBasis b = craig_bampton_basis(*full, s, "beam");
    const int kept = static_cast<int>(b.frequencies.size());
    EXPECT_LE(b.estimate.static_error, tol);
    EXPECT_LE(b.estimate.frequency_error, tol);
    int smaller = kept - 1;
    while (smaller >= 1 && craig_bampton_basis(*full, smaller, "beam").frequencies.size() >= kept)
      --smaller;
    if (smaller >= 1) {
      const TruncationEstimate e = check.estimate(craig_bampton_basis(*full, smaller, "beam").phi);
      EXPECT_TRUE(e.static_error > tol || e.frequency_error > tol)
          << "tol " << tol << ": " << smaller << " modes would do";
    }
    EXPECT_LE(kept, previous) << "tol " << tol;
    previous = kept;
  }
  // with every normal mode the basis is complete: the estimates vanish (to rounding)
  const TruncationEstimate all =
      check.estimate(craig_bampton_basis(*full, full->inv.n - 6, "beam").phi);
  EXPECT_LT(all.static_error, 1e-6);
  EXPECT_LT(all.frequency_error, 1e-6);
}

TEST(ModalBeam, AutoMeetsItsTargetOnTheTipHistory) {
  // ForceXZTorqueXZ (the thesis's damping, nelm 20), 0.05 s of the step response against the
  // full beam at the same tight tolerance: the tip's translation and twist stay within mode_tol
  // of their peaks. The estimate is a conservative heuristic (a sum of worst cases over the
  // modes), not a bound, so the runs sit well inside it (measured over 0.1 s: tol 0.1 gives
  // 1.2e-4 and 6.0e-3, tol 0.01 gives 5.1e-6 and 2.4e-4); the solver's own error, 1e-9
  // relative, is far below. A rank-by-rank frequency match (the first version) gave 0.17 at
  // tol 0.1 and failed here.
  const test::Params full{{"nelm", 20.0}};
  const auto a = test::assemble_named("ForceXZTorqueXZ", full);
  SolverOptions o = find_model("ForceXZTorqueXZ").defaults;
  o.t_end = 0.05;
  o.dt_out = 2e-4;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  const auto ta = test::simulate_into_memory(a.dae, o);
  double u_peak = 0.0, twist_peak = 0.0;
  for (std::size_t k = 0; k < ta.t.size(); ++k) {
    u_peak = std::max(u_peak, std::hypot(ta("beam.u_b[2]", k), ta("beam.u_b[3]", k)));
    twist_peak = std::max(twist_peak, std::abs(ta("beam.theta_b[1]", k)));
  }
  for (double tol : {1e-1, 1e-2}) {
    test::Params modal = full;
    modal.emplace_back("modes", -1.0);
    modal.emplace_back("mode_tol", tol);
    const auto b = test::assemble_named("ForceXZTorqueXZ", modal);
    ASSERT_EQ(b.dae.structure().notes.size(), 1u);
    EXPECT_THAT(b.dae.structure().notes[0], ::testing::HasSubstr("modes = auto"));
    const auto tb = test::simulate_into_memory(b.dae, o);
    ASSERT_EQ(ta.t.size(), tb.t.size());
    double u = 0.0;
    for (std::size_t k = 0; k < ta.t.size(); ++k)
      u = std::max(u, std::hypot(ta("beam.u_b[2]", k) - tb("beam.u_b[2]", k),
                                 ta("beam.u_b[3]", k) - tb("beam.u_b[3]", k)));
    EXPECT_LT(u / u_peak, tol) << "tol " << tol;
    EXPECT_LT(apart(ta, tb, "beam.u_b[1]", u_peak), tol) << "axial, tol " << tol;
    EXPECT_LT(apart(ta, tb, "beam.theta_b[1]", twist_peak), tol) << "tol " << tol;
  }
}

TEST(ModalBeam, TheModalChoiceIsOneOfThreeAndItsErrorsAreNamed) {
  auto message = [](const test::Params& p) {
    try {
      test::assemble_named("ForceXZTorqueXZ", p);
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message({{"modes", 6.0}, {"f_max", 2000.0}}),
              ::testing::HasSubstr("ForceXZTorqueXZ.f_max: is a choice of modes of its own"));
  EXPECT_THAT(message({{"modes", 6.0}, {"mode_tol", 1e-2}}),
              ::testing::HasSubstr("ForceXZTorqueXZ.mode_tol: applies to modes = auto only"));
  EXPECT_THAT(message({{"modes", -2.0}}), ::testing::HasSubstr("ForceXZTorqueXZ.modes"));
  // DynBeam's own checks, for a C++ user
  DynBeam::Params p;
  p.modes = 4;
  p.f_max = 1000.0;
  Model m;
  EXPECT_THROW(m.add<DynBeam>("beam", p), ParameterError);
  p.modes = DynBeam::kAutoModes;
  p.f_max = 0.0;
  p.mode_tol = 2.0;
  try {
    m.add<DynBeam>("beam2", p);
    FAIL() << "mode_tol 2 accepted";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("beam2.mode_tol: must lie in (0, 1), got 2"));
  }
}

TEST(QuasiStaticBeam, KeepsTheBendingSpectrumAndOneAxialAndOneTorsionMode) {
  // A straight beam's axial, torsion and bending dofs are uncoupled (thin Euler–Bernoulli
  // element), so condensing the interior's axial and torsion dofs leaves every bending
  // frequency as it was and replaces the nelm axial and nelm torsion modes by one each: the
  // tip's, with the interior following the static shape, linear in x for a uniform bar and
  // shaft (exact in the linear elements). Its Rayleigh quotient is the closed form
  //   ω² = (EA/L)/(ρA·L/3) = 3E/(ρL²),   ω² = (G·K_v/L)/(ρ·I_p·L/3) = 3G·K_v/(ρ·I_p·L²),
  // 10 % above the continuum's first (π/2)² (√3 against π/2).
  BeamSpec spec;
  spec.nelm = 12;
  spec.section = CrossSection::rectangle(0.05, 0.03);  // distinct bending frequencies in y, z
  const auto full = beam_data("beam", spec, {});
  const int n = full->inv.n;
  // the beam DynBeam builds with the option (its own choice of dofs)
  DynBeam::Params p;
  p.beam = spec;
  p.quasi_static = true;
  Model model;
  const FlexibleData* reduced = &model.add<DynBeam>("beam", p).data();
  ASSERT_EQ(reduced->inv.n, n - 2 * (spec.nelm - 1));
  const Eigen::VectorXd f_r = frequencies(reduced->inv.K, reduced->inv.mff);
  EXPECT_EQ(quasi_static_dofs(spec.nelm).size(), 2u * (spec.nelm - 1));
  // the full beam's bending frequencies: modes without axial or torsion content
  const Eigen::MatrixXd kd(full->inv.K), md(full->inv.mff);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kd, md);
  std::vector<double> bending;
  for (int j = 0; j < n; ++j) {
    double fast_part = 0.0;
    for (int i = 0; i < n; i += 6)
      fast_part += std::abs(eig.eigenvectors()(i, j)) + std::abs(eig.eigenvectors()(i + 3, j));
    if (fast_part < 1e-9 * eig.eigenvectors().col(j).cwiseAbs().sum())
      bending.push_back(std::sqrt(eig.eigenvalues()(j)) / (2.0 * M_PI));
  }
  ASSERT_EQ(static_cast<int>(bending.size()), 4 * spec.nelm);
  const CrossSection& c = spec.section;
  const double f_axial = std::sqrt(3.0 * spec.E / spec.rho) / (2.0 * M_PI * spec.L);
  const double f_torsion =
      std::sqrt(3.0 * spec.G * c.K_v / (spec.rho * (c.I_y + c.I_z))) / (2.0 * M_PI * spec.L);
  std::vector<double> expected = bending;
  expected.push_back(f_axial);
  expected.push_back(f_torsion);
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(f_r.size(), static_cast<Eigen::Index>(expected.size()));
  // the dense eigensolver's rounding: about eps·λ_max/λ_min ≈ 4e-10 relative in λ at the bottom
  // of this spectrum (25 Hz .. 33 kHz)
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR(f_r(static_cast<Eigen::Index>(i)), expected[i], 1e-8 * expected[i]) << "rank " << i;
}

TEST(QuasiStaticBeam, StaticsAreTheFullBeamsAndTheOptionIsNamed) {
  // loads at frame_b act on retained dofs: static condensation is exact there
  const test::Params full{{"nelm", 15.0}};
  test::Params qs = full;
  qs.emplace_back("quasi_static", 1.0);
  const auto a = test::assemble_named("ForceXZTorqueXZ", full);
  const auto b = test::assemble_named("ForceXZTorqueXZ", qs);
  EXPECT_EQ(b.dae.structure().states.size(), 2u * (6 * 15 - 2 * 14));
  const StaticResult sa = solve_static(a.dae), sb = solve_static(b.dae);
  for (const char* name : kTip) {
    const double x = sa.y[a.dae.find(name)], y = sb.y[b.dae.find(name)];
    EXPECT_NEAR(y, x, 1e-9 * std::abs(x) + 1e-15) << name;
  }
  ASSERT_EQ(b.dae.structure().notes.size(), 1u);
  EXPECT_THAT(b.dae.structure().notes[0], ::testing::HasSubstr("quasi-static axial and torsion"));
  try {
    test::assemble_named("ForceXZTorqueXZ", {{"quasi_static", 1.0}, {"modes", 6.0}});
    FAIL() << "quasi_static with modes accepted";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("beam.quasi_static: applies to the full beam"));
  }
}

TEST(ModalBeam, AutoOnASingleElementKeepsTheStaticModes) {
  // nelm 1: frame_b's six dofs are the whole beam, no interior to take modes from; auto then
  // keeps the static modes, which are the beam itself (statics and dynamics exact)
  const auto a = test::assemble_named("ForceXZTorqueXZ", {{"nelm", 1.0}});
  const auto b = test::assemble_named("ForceXZTorqueXZ", {{"nelm", 1.0}, {"modes", -1.0}});
  ASSERT_EQ(b.dae.structure().notes.size(), 1u);
  EXPECT_THAT(b.dae.structure().notes[0], ::testing::HasSubstr("+ 0 normal modes"));
  const StaticResult sa = solve_static(a.dae), sb = solve_static(b.dae);
  for (const char* name : kTip) {
    const double x = sa.y[a.dae.find(name)], y = sb.y[b.dae.find(name)];
    EXPECT_NEAR(y, x, 1e-9 * std::abs(x) + 1e-15) << name;
  }
}

TEST(QuasiStaticBeam, AStartKeepsTheRetainedValues) {
  // FreeBeam starts bent by a tip load: its start field is the static response to frame_b's
  // load, which the condensation reproduces exactly, so the tip starts where the full one does
  expect_the_full_start({{"quasi_static", 1.0}});
}

}  // namespace
}  // namespace flexframe
