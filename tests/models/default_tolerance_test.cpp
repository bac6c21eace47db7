// The rigid models' default tolerances conserve energy: over each model's own default run, with
// the defaults that `flexframe run MODEL` uses, the total energy stays within 1e-6 of the model's
// energy scale. Near an unstable equilibrium (a pendulum released at 179.9°) the energy error
// stays below the margin that keeps it from going over the top.
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;

/// Largest |E(t) − E(0)| over a run.
template <class Energy>
double energy_drift(const test::Trajectory& tr, Energy energy) {
  const double e0 = energy(0);
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) worst = std::max(worst, std::abs(energy(k) - e0));
  return worst;
}

/// Pendulum energy ½·m·L²·ω² − m·g·L·cos φ (L = m = 1, its defaults).
double pendulum_energy(const test::Trajectory& tr, std::size_t k) {
  const double phi = tr("rev.phi", k), w = tr("rev.w", k);
  return 0.5 * w * w - kG * std::cos(phi);
}

TEST(DefaultTolerances, PendulumConservesEnergyToOneInAMillionOfMgL) {
  for (const char* model : {"Pendulum", "ReversedPendulum"}) {
    const auto a = test::assemble_named(model);
    const auto tr = test::simulate_into_memory(a.dae, find_model(model).defaults);
    // energy scale m·g·L = 9.81 J
    EXPECT_LT(energy_drift(tr, [&](std::size_t k) { return pendulum_energy(tr, k); }), 1e-6 * kG)
        << model;
  }
}

TEST(DefaultTolerances, PendulumReleasedAt179point9DegreesNeverGoesOverTheTop) {
  const auto a = test::assemble_named("Pendulum", {{"phi0", 179.9}});
  const auto tr = test::simulate_into_memory(a.dae, find_model("Pendulum").defaults);
  // it turns back when its energy stays below m·g·L, the energy at the top: the margin is
  // m·g·L·(1 − cos(0.1°)) = 1.49e-5 J
  const double margin = kG * (1.0 - std::cos(0.1 * kPi / 180.0));
  const double drift = energy_drift(tr, [&](std::size_t k) { return pendulum_energy(tr, k); });
  EXPECT_LT(drift, 0.5 * margin);  // half the margin: the run is not at the edge of failing
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    ASSERT_LT(std::abs(tr("rev.phi", k)), kPi) << "over the top at t = " << tr.t[k];
}

TEST(DefaultTolerances, PendulumChainConservesEnergyToOneInAMillionOfItsScale) {
  const auto a = test::assemble_named("PendulumChain");  // 3 links, L = 0.5 m, m = 1 kg
  const auto tr = test::simulate_into_memory(a.dae, find_model("PendulumChain").defaults);
  auto energy = [&](std::size_t k) {
    double e = 0.0;
    for (int i = 1; i <= 3; ++i) {
      const std::string link = "link" + std::to_string(i);
      const auto b = test::frame_state(tr, link + ".frame_b", k);  // the mass sits at frame_b
      const auto f = test::frame_state(tr, link + ".frame_a", k);
      e += 0.5 * b.v.squaredNorm() + 0.5 * 1e-4 * f.w.squaredNorm() + kG * b.r(1);
    }
    return e;
  };
  // energy scale: the potential energy of the chain hanging straight, Σ m·g·(i·L) = 29.4 J
  EXPECT_LT(energy_drift(tr, energy), 1e-6 * kG * (0.5 + 1.0 + 1.5));
}

TEST(DefaultTolerances, FreeFallConservesEnergyToOneInAMillion) {
  const auto a = test::assemble_named("FreeFall");  // m = 2 kg, I = diag(0.1, 0.2, 0.25)
  const auto tr = test::simulate_into_memory(a.dae, find_model("FreeFall").defaults);
  auto energy = [&](std::size_t k) {
    const auto s = test::frame_state(tr, "body.frame_a", k);
    const Vec3d I(0.1, 0.2, 0.25);
    return 0.5 * 2.0 * s.v.squaredNorm() + 0.5 * s.w.cwiseProduct(s.w).dot(I) + 2.0 * kG * s.r(1);
  };
  EXPECT_LT(energy_drift(tr, energy), 1e-6 * energy(0));  // energy(0) = 27.6 J
}

}  // namespace
}  // namespace flexframe
