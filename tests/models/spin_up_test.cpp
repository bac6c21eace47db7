// SpinUpBeam: geometric stiffening of a spinning cantilever. The linearised bending frequencies
// against the Southwell relation, the AD Jacobian of the stiffened beam, and Kane, Ryan and
// Banerjee's spin-up: bounded and settling with stiffening, like a chain of short beams without
// it, divergent for one beam without it.
#include <gtest/gtest.h>

#include <algorithm>

#include "flexframe/core/errors.hpp"
#include "flexframe/solver/linear_modes.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Frequencies [rad/s] of the oscillatory modes below `limit` of the DAE linearised at
/// (t, y, y' = 0), ascending: Im λ of the finite eigenvalues with Im λ > 0 (solver/linear_modes).
std::vector<double> linear_frequencies(const Dae& dae, double t, const std::vector<double>& y,
                                       double limit) {
  std::vector<double> w;
  for (const LinearMode& m : linear_modes(dae, t, y))
    if (m.lambda.imag() > 1e-6 && std::abs(m.lambda) < limit) w.push_back(m.lambda.imag());
  std::sort(w.begin(), w.end());
  return w;
}

/// The thesis's 1 m, 50 mm square aluminium beam on the hub, spinning steadily at Ω (the spin-up
/// took 1 ms, the state is taken at t = 1 s), undamped: its two lowest frequencies.
std::vector<double> spinning_frequencies(double Omega, bool stiffening) {
  auto a = test::assemble_named("SpinUpBeam", {{"L", 1.0},
                                               {"h", 0.05},
                                               {"w", 0.05},
                                               {"E", 7e10},
                                               {"G", 2.6e10},
                                               {"rho", 2700.0},
                                               {"nelm", 8.0},
                                               {"Omega", Omega},
                                               {"T", 1e-3},
                                               {"zeta", 0.0},
                                               {"stiffening", stiffening ? 1.0 : 0.0}});
  StaticOptions so;
  so.time = 1.0;  // steady spin: q̇ = 0 in the hub frame, the centrifugal stretch
  const StaticResult s = solve_static(a.dae, so);
  std::vector<double> y(a.dae.size());  // the solver's numbering, as the Jacobian reads it
  a.dae.restrict(s.y.data(), y.data());
  return linear_frequencies(a.dae, so.time, y, 1e4);
}

/// Southwell coefficient of the first clamped-free mode: dω²/dΩ² at Ω = 0 for bending out of
/// the plane of rotation, by first-order perturbation of the continuum, ∫N̂·φ'² / ∫ρA·φ² with
/// N̂ = ρA·(L² − x²)/2 the centrifugal force per Ω² and φ the non-rotating mode (L = 1 here).
double southwell_coefficient() {
  const double b = 1.875104068711961;  // cos(b)·cosh(b) = −1
  const double s = (std::cosh(b) + std::cos(b)) / (std::sinh(b) + std::sin(b));
  auto phi = [&](double x) {
    return std::cosh(b * x) - std::cos(b * x) - s * (std::sinh(b * x) - std::sin(b * x));
  };
  auto dphi = [&](double x) {
    return b * (std::sinh(b * x) + std::sin(b * x) - s * (std::cosh(b * x) - std::cos(b * x)));
  };
  double num = 0.0, den = 0.0;  // Simpson, 2000 intervals: error ~ 1e-14
  const int m = 2000;
  for (int i = 0; i <= m; ++i) {
    const double x = double(i) / m, wt = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    num += wt * 0.5 * (1 - x * x) * dphi(x) * dphi(x);
    den += wt * phi(x) * phi(x);
  }
  return num / den;
}

TEST(SpinningBeam, SouthwellCoefficientOfTheClampedBeamIs1point193) {
  // the published value (Southwell and Gough 1921; e.g. Wright et al. 1982): our quadrature of
  // the perturbation formula must reproduce it to its four digits
  EXPECT_NEAR(southwell_coefficient(), 1.193, 5e-4);
}

TEST(SpinningBeam, FirstBendingFrequenciesStiffenAsSouthwellSays) {
  const double Ks = southwell_coefficient();
  const double w0 = spinning_frequencies(0.0, true)[0];
  // the clamped continuum's 1.8751²·√(EI/(ρA·L⁴)) = 258.4 rad/s, to the 8 elements' 1e-5
  const double EI = 7e10 * std::pow(0.05, 4) / 12, rhoA = 2700 * 0.05 * 0.05;
  EXPECT_NEAR(w0, std::pow(1.875104068711961, 2) * std::sqrt(EI / rhoA), 1e-3 * w0);
  // Ω = 0.3·ω0: far enough for the spin to move ω² by 10 %, near enough for the slope of ω²
  // against Ω² to be the one at Ω = 0 up to the O(Ω²/ω2²) mode-shape change (measured below)
  const double Omega = 80.0, O2 = Omega * Omega;
  auto slope = [&](double w) { return (w * w - w0 * w0) / O2; };
  const std::vector<double> with = spinning_frequencies(Omega, true);
  const std::vector<double> without = spinning_frequencies(Omega, false);
  ASSERT_GE(with.size(), 2u);
  ASSERT_GE(without.size(), 2u);
  // out of the plane of rotation: ω² = ω0² + K_s·Ω²; in the plane, the centrifugal softening
  // −Ω² of the deflection on top: ω² = ω0² + (K_s − 1)·Ω². Measured 1.1920 and 0.1880 against
  // K_s = 1.1933: 1.4e-3 is the mode-shape change at Ω = 0.3·ω0, and in the plane the Coriolis
  // coupling to the axial modes takes 3.5e-3 more (−1.0035 without stiffening, below). The
  // tolerance 0.01 covers both twice and is 1 % of K_s
  EXPECT_NEAR(slope(with[0]), Ks - 1.0, 0.01);  // in plane, the lower
  EXPECT_NEAR(slope(with[1]), Ks, 0.01);        // out of plane
  // without stiffening the linear FFRF beam only softens in the plane, by exactly Ω²: the test
  // tells the two apart (a slope error of 1.19 is 100 times its tolerance)
  EXPECT_NEAR(slope(without[0]), -1.0, 0.01);
  EXPECT_NEAR(slope(without[1]), 0.0, 0.01);
}

TEST(SpinUpBeam, StiffenedJacobianMatchesCentralDifferences) {
  // the K_G·q term depends on the unknowns f_b, a_0, T and w of the beam's frames: the AD
  // Jacobian must carry those columns (off-pattern entries fail too)
  // a soft, light beam (E = 100 Pa, ρ = 1000 kg/m³ on a 0.1 m square): every residual term, K·q
  // and K_G·q alike, is of size 1, so central differences are not swamped by rounding (with
  // aluminium, K·q ~ 1e8 leaves them only 1e-2)
  auto a = test::assemble_named("SpinUpBeam", {{"L", 1.0},
                                               {"h", 0.1},
                                               {"w", 0.1},
                                               {"E", 100.0},
                                               {"G", 40.0},
                                               {"rho", 1000.0},
                                               {"nelm", 2.0},
                                               {"segments", 2.0}});
  const auto [y, yp] = test::perturbed_state(a.dae, 11, 0.3);
  // as tests/core/jacobian_test.cpp: central differences are good to ~1e-9 relative here
  for (double cj : {0.0, 1.0, 250.0})
    EXPECT_LT(test::jacobian_mismatch(a.dae, 7.0, cj, y, yp), 1e-7) << "cj = " << cj;
}

// ---- Kane, Ryan and Banerjee's spin-up: the 8 m beam to Ω = 6 rad/s in T = 15 s (defaults)

/// The tip's deflection in the hub frame at every output: T_hub·(r_tip − r_hub) − (L, 0, 0).
std::vector<Vec3d> tip_in_hub(const test::Trajectory& tr, const std::string& tip, double L) {
  std::vector<Vec3d> out;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const test::FrameState hub = test::frame_state(tr, "hub.frame_b", k);
    const test::FrameState end = test::frame_state(tr, tip, k);
    out.push_back(hub.T * (end.r - hub.r) - Vec3d(L, 0, 0));
  }
  return out;
}

/// Defaults but rtol 1e-5 (the tip histories move by 3e-5 m from rtol 1e-6, 5e-5 of the peak),
/// to t_end, output every 0.05 s.
SolverOptions kane_options(double t_end) {
  SolverOptions o = find_model("SpinUpBeam").defaults;
  o.t_end = t_end;
  o.rtol = 1e-5;
  o.atol = 1e-7;
  return o;
}

double peak_in_plane(const std::vector<Vec3d>& tip) {
  double peak = 0.0;
  for (const Vec3d& u : tip) peak = std::max(peak, std::abs(u(1)));
  return peak;
}

constexpr double kKaneL = 8.0, kKaneOmega = 6.0, kKaneT = 15.0;

/// The stiffened single beam of 10 elements over 20 s (0.6 s to run), once per test process.
const std::vector<Vec3d>& stiffened_kane_tip(std::vector<double>* times = nullptr) {
  static std::vector<double> t;
  static const std::vector<Vec3d> tip = [] {
    auto a = test::assemble_named("SpinUpBeam");
    const test::Trajectory tr = test::simulate_into_memory(a.dae, kane_options(20.0));
    t = tr.t;
    const std::vector<Vec3d> u = tip_in_hub(tr, "beam.frame_b", kKaneL);
    // for one beam the hub frame is frame_a: the deflection is the beam's own output u_b. Both
    // come from one output projection, consistent to its backward error 1e-3·rtol = 1e-8 times
    // the size of the pose rows' terms (|r| ~ 8 m): ~1e-7 m (measured 1.2e-7 m); a kinematic
    // error would show at 1e-3 m
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(u[k](i), tr("beam.u_b[" + std::to_string(i + 1) + "]", k), 1e-6);
    return u;
  }();
  if (times) *times = t;
  return tip;
}

TEST(KaneSpinUp, StiffenedBeamStaysBoundedSettlesAndStretchesAsTheClosedForm) {
  std::vector<double> t;
  const std::vector<Vec3d>& tip = stiffened_kane_tip(&t);
  ASSERT_NEAR(t.back(), 20.0, 1e-9);
  const double peak = peak_in_plane(tip);
  // bounded: below the static deflection of the non-spinning cantilever under the largest
  // tangential inertia load ρA·θ̈_max·x, θ̈_max = 2Ω/T; 11·q0·L⁴/(120·EI) = 0.86 m with
  // q0 = ρA·θ̈_max·L. The spin-up is slow (T is 7 first periods), and spin only stiffens.
  // Measured 0.752 m at t = 6.55 s.
  const double A = 7.2968e-5, I = 8.2189e-9, E = 6.8952e10, rho = 2766.7;
  const double q0 = rho * A * 2 * kKaneOmega / kKaneT * kKaneL;
  EXPECT_LT(peak, 11 * q0 * std::pow(kKaneL, 4) / (120 * E * I));
  EXPECT_GT(peak, 0.05 * kKaneL);  // and it does bend: the hub drags it back by 0.75 m
  // settles: after T the hub turns steadily and the beam swings about its straight, stretched
  // shape with what the smooth spin-up left (θ̈ = 0 at T); measured 0.83 % of the peak, 2 % allowed
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= kKaneT) {
      EXPECT_LT(std::abs(tip[k](1)), 0.02 * peak) << t[k];
    }
  // the steady centrifugal stretch of the tip, ρ·Ω²·L³/(3E) = 0.247 mm (the axial modes are
  // overdamped, so it is steady by then; 1 %: the small swing and the ω²·u feedback, 1e-5)
  EXPECT_NEAR(tip.back()(0), rho * kKaneOmega * kKaneOmega * std::pow(kKaneL, 3) / (3 * E),
              0.01 * 2.47e-4);
}

TEST(KaneSpinUp, ChainOfTwentyBeamsWithoutStiffeningAgreesWithTheStiffenedBeam) {
  // each of 20 beams is 0.4 m long, 400 times stiffer in its own bending than the whole beam:
  // its own softening is negligible, and the finite rotations between the beams carry the
  // centrifugal stiffening. 6 s to run (the chain is 20 flexible bodies).
  std::vector<double> t;
  const std::vector<Vec3d>& single = stiffened_kane_tip(&t);
  auto a =
      test::assemble_named("SpinUpBeam", {{"segments", 20.0}, {"nelm", 1.0}, {"stiffening", 0.0}});
  const test::Trajectory tr = test::simulate_into_memory(a.dae, kane_options(20.0));
  const std::vector<Vec3d> chain = tip_in_hub(tr, "beam20.frame_b", kKaneL);
  ASSERT_EQ(chain.size(), single.size());
  const double peak = peak_in_plane(single);
  double worst = 0.0;
  for (std::size_t k = 0; k < chain.size(); ++k)
    worst = std::max(worst, std::abs(chain[k](1) - single[k](1)));
  // within 5 % of the peak at every output (measured 0.58 %, 4.4 mm, at t = 9.35 s)
  EXPECT_LT(worst, 0.05 * peak);
}

TEST(KaneSpinUp, SingleBeamWithoutStiffeningDiverges) {
  // past Ω = ω1 = 2.91 rad/s (t ≈ 7.4 s) the in-plane mode of the linear FFRF beam grows like
  // exp(√(Ω² − ω1²)·t): by 9 s the tip is 77 m (ten beam lengths) behind. The solver follows
  // the growth without complaint (to 1e16 m by 16 s), so the test asserts the growth itself,
  // on a short run (0.5 s)
  auto a = test::assemble_named("SpinUpBeam", {{"stiffening", 0.0}});
  const test::Trajectory tr = test::simulate_into_memory(a.dae, kane_options(9.0));
  const std::vector<Vec3d> tip = tip_in_hub(tr, "beam.frame_b", kKaneL);
  const double stiffened_peak = peak_in_plane(stiffened_kane_tip());
  EXPECT_GT(std::abs(tip.back()(1)), kKaneL);  // beyond any meaning: longer than the beam
  EXPECT_GT(std::abs(tip.back()(1)), 10 * stiffened_peak);
  // and already before the critical speed it lags more than the stiffened beam: at 5 s
  // (Ω = 1.17 rad/s) measured 0.74 m against 0.62 m
  const std::size_t k5 = 100;  // t = 5 s
  ASSERT_NEAR(tr.t[k5], 5.0, 1e-9);
  EXPECT_GT(std::abs(tip[k5](1)), std::abs(stiffened_kane_tip()[k5](1)));
}

}  // namespace
}  // namespace flexframe
