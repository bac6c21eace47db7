// Geometric stiffness of the beam's axial force (flexframe/components/beam/invariants.hpp): the
// slopes against the shape functions, one element against the classic consistent matrix, the whole
// beam against closed-form energies of polynomial deflections, the FlexibleData checks, and the
// tip-load path N_b in a beam-column against its closed form.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/solver/ida_solver.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

BeamSpec beam(int nelm) {
  BeamSpec b;  // 50 mm square, E = 70 GPa, ρ = 2700 kg/m³
  b.L = 2.0;   // not 1 m, so that the powers of L are told apart
  b.nelm = nelm;
  return b;
}

TEST(GeometricStiffness, SlopesAreTheXDerivativesOfTheTransverseShapes) {
  const double l = 0.4, h = 1e-6;
  for (double xi : {0.0, 0.2, 0.5, 0.9, 1.0}) {
    const Eigen::Matrix<double, 2, 12> D = beam_shape_slope(xi, l);
    // d/dx = (1/l)·d/dξ; central difference in ξ, truncation ~ h² (cubics), rounding ~ 1e-16/h
    const Eigen::Matrix<double, 3, 12> fd =
        (beam_shape(xi + h, l) - beam_shape(xi - h, l)) / (2 * h * l);
    EXPECT_LT((D - fd.bottomRows(2)).cwiseAbs().maxCoeff(), 1e-8) << xi;
  }
}

TEST(GeometricStiffness, ConstantForceGivesTheConsistentEulerBernoulliMatrix) {
  const BeamSpec b = beam(5);
  const double l = b.L / b.nelm;
  // ∫H'ᵀH' dx for the Hermite cubics of (v1, θ1, v2, θ2): 1/(30 l)·[36, 3l, −36, 3l; …]
  const double k[4][4] = {{36, 3 * l, -36, 3 * l},
                          {3 * l, 4 * l * l, -3 * l, -l * l},
                          {-36, -3 * l, 36, -3 * l},
                          {3 * l, -l * l, -3 * l, 4 * l * l}};
  const int vz[4] = {1, 5, 7, 11}, wy[4] = {2, 4, 8, 10};
  const double sign[4] = {1, -1, 1, -1};  // θy = −w'
  Eigen::Matrix<double, 12, 12> expected = Eigen::Matrix<double, 12, 12>::Zero();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      expected(vz[r], vz[c]) = k[r][c] / (30 * l);
      expected(wy[r], wy[c]) = k[r][c] / (30 * l) * sign[r] * sign[c];
    }
  for (int j : {1, 3, 5}) {  // per unit N_b: the same for every element
    const BeamGeometricStiffness kg = beam_element_geometric_stiffness(b, j);
    // Gauss points and weights carry 15 digits: 1e-13 of the largest entry (36/(30 l) = 3)
    EXPECT_LT((kg[0] - expected).cwiseAbs().maxCoeff(), 1e-13 * 3.0) << j;
  }
}

/// q of the deflection v = w = c·x^p at the nodes of the reduced beam (node 1 removed):
/// v = c·x^p, θz = v', w = c·x^p, θy = −w'.
Eigen::VectorXd polynomial_deflection(const BeamSpec& b, int p, double c) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6 * b.nelm);
  for (int i = 1; i <= b.nelm; ++i) {
    const double x = b.L * i / b.nelm;
    const double v = c * std::pow(x, p), dv = c * p * std::pow(x, p - 1);
    q(6 * (i - 1) + 1) = v;
    q(6 * (i - 1) + 5) = dv;
    q(6 * (i - 1) + 2) = v;
    q(6 * (i - 1) + 4) = -dv;
  }
  return q;
}

TEST(GeometricStiffness, WholeBeamEnergiesOfQuadraticAndCubicDeflectionsAreExact) {
  // Hermite cubics hold v = x² and x³ exactly, so qᵀ·KG·q = 2·∫n(x)·(v')² dx exactly (v and w),
  // with n = 1, −ρA·(L − x) and ρA·(L² − x²)/2 for KG[0], KG[1] and KG[2]: the x³ case has an
  // integrand of degree 6, so it also checks that the quadrature is exact
  const BeamSpec b = beam(4);
  const double L = b.L, rhoA = b.rho * b.section.A;
  const std::array<SparseMatrixd, 3> kg = beam_geometric_stiffness(b);
  const double c = 1e-3;
  // ∫(2x)² = 4L³/3, −ρA·∫(L − x)·4x² = −ρA·L⁴/3, ρA·∫(L² − x²)/2·4x² = 4ρA·L⁵/15
  const double quadratic[3] = {4 * std::pow(L, 3) / 3, -rhoA * std::pow(L, 4) / 3,
                               4 * rhoA * std::pow(L, 5) / 15};
  // ∫(3x²)² = 9L⁵/5, −ρA·∫(L − x)·9x⁴ = −3ρA·L⁶/10, ρA·∫(L² − x²)/2·9x⁴ = 9ρA·L⁷/35
  const double cubic[3] = {9 * std::pow(L, 5) / 5, -3 * rhoA * std::pow(L, 6) / 10,
                           9 * rhoA * std::pow(L, 7) / 35};
  for (int p : {2, 3}) {
    const Eigen::VectorXd q = polynomial_deflection(b, p, c);
    for (int k = 0; k < 3; ++k) {
      const double energy = q.dot(kg[k] * q);
      const double expected = 2 * c * c * (p == 2 ? quadratic[k] : cubic[k]);
      // 15-digit Gauss data and the sums of four elements: 1e-12 relative
      EXPECT_NEAR(energy, expected, 1e-12 * std::abs(expected))
          << "p = " << p << ", KG[" << k << "]";
    }
  }
  // an axial stretch u = x has no transverse slope: KG does not see it
  Eigen::VectorXd stretch = Eigen::VectorXd::Zero(6 * b.nelm);
  for (int i = 1; i <= b.nelm; ++i) stretch(6 * (i - 1)) = b.L * i / b.nelm;
  for (int k = 0; k < 3; ++k) EXPECT_EQ((kg[k] * stretch).cwiseAbs().maxCoeff(), 0.0);
}

TEST(GeometricStiffness, BeamDataCarriesTheMatricesOnlyWhenAsked) {
  const BeamSpec b = beam(3);
  EXPECT_EQ(beam_data("beam", b, RayleighDamping{})->KG[0].size(), 0);
  const auto data =
      beam_data("beam", b, RayleighDamping{}, /*exact_torque_port=*/true, /*stiffening=*/true);
  for (const SparseMatrixd& k : data->KG) {
    EXPECT_EQ(k.rows(), data->inv.n);
    EXPECT_EQ(k.cols(), data->inv.n);
  }
  // a FlexibleData with KG of the wrong size is refused, by owner
  FlexibleData bad = *data;
  bad.KG[1] = SparseMatrixd(3, 3);
  try {
    bad.prepare("body");
    FAIL() << "no ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("body.data: KG"));
  }
}

/// Static tip deflection along y of the clamped thesis beam (nelm 10, with stiffening) under a
/// world-fixed tip load (P, F, 0): an axial dead load P and a transverse F.
double beam_column_tip(double P, double F) {
  Model m;
  m.add<World>("world", World::Params{Vec3d::Zero()});
  auto& clamp = m.add<Fixed>("clamp");
  DynBeam::Params bp;
  bp.beam.nelm = 10;
  bp.stiffening = true;
  auto& beam = m.add<DynBeam>("beam", bp);
  auto& load = m.add<WorldForce>(
      "load",
      WorldForce::Params{{TimeFunction::constant(P), TimeFunction::constant(F), TimeFunction()}});
  m.connect(clamp.frame_b, beam.frame_a);
  m.connect(beam.frame_b, load.frame_b);
  const Dae dae = assemble(m);
  return solve_static(dae).y[dae.find("beam.u_b[2]")];
}

TEST(GeometricStiffness, TipTensionAndCompressionGiveTheBeamColumnDeflections) {
  // EI·v'' = F·(L − x) − P·(δ − v), v(0) = v'(0) = 0: with k = √(|P|/EI),
  //   tension:      δ = F/P·(L − tanh(kL)/k),  compression: δ = F/|P|·(tan(kL)/k − L).
  // P = ±P_cr/2, P_cr = π²EI/(4L²) the cantilever's buckling load: δ is 0.671 and 1.986 times
  // F·L³/(3EI). This checks the N_b path: frame_b's axial force on the beam, tension positive.
  const BeamSpec b;
  const double L = b.L, EI = b.E * b.section.I_z, F = 10.0;
  const double Pcr = kPi * kPi * EI / (4 * L * L), P = 0.5 * Pcr, k = std::sqrt(P / EI);
  const double tension = F / P * (L - std::tanh(k * L) / k);
  const double compression = F / P * (std::tan(k * L) / k - L);
  // 10 cubic elements against the exact hyperbolic and trigonometric shapes: the consistent
  // K_G's discretisation error at kL = 1.11 (measured −1.4e-7 and −4.2e-7); 1e-5 allowed
  EXPECT_NEAR(beam_column_tip(P, F), tension, 1e-5 * tension);
  EXPECT_NEAR(beam_column_tip(-P, F), compression, 1e-5 * compression);
}

}  // namespace
}  // namespace flexframe
