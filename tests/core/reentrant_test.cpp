// One const Dae evaluated from two threads at once, each with its own Workspace: every residual
// and Jacobian must be bit-identical to a serial evaluation at the same (t, cj, y, y'). All
// evaluation scratch (a beam's S_kl·q products, its elastic residual) lives in the Workspace, so
// the threads share nothing they write; scratch kept in the components would be overwritten by
// the other thread in the middle of an evaluation and show here as mismatches.
#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <vector>

#include "models/bare_ode.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

/// The arguments of one evaluation and its serial results.
struct Case {
  double t = 0.0, cj = 0.0;
  std::vector<double> y, yp, r, values;
};

std::vector<Case> serial_cases(const Dae& dae, int n_cases) {
  std::vector<Case> cases(n_cases);
  Dae::Workspace ws = dae.make_workspace();
  for (int k = 0; k < n_cases; ++k) {
    Case& c = cases[k];
    // a beam's deformations stay small (1e-3), the rest spreads by 0.3
    auto state = test::perturbed_state(dae, 100 + k, 0.3, 1e-3);
    c.y = std::move(state.y);
    c.yp = std::move(state.yp);
    c.t = 0.0137 * k;
    c.cj = k % 3 == 0 ? 0.0 : 10.0 * k;
    c.r.resize(dae.size());
    c.values.resize(dae.nnz());
    dae.residual(c.t, c.y.data(), c.yp.data(), c.r.data(), ws);
    dae.jacobian(c.t, c.cj, c.y.data(), c.yp.data(), c.values.data(), ws);
  }
  return cases;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// Evaluates every case `rounds` times from each of two threads, thread 0 in order and thread 1
/// in reverse (so the two are at different arguments), and returns the mismatches per thread.
std::vector<int> concurrent_mismatches(const Dae& dae, const std::vector<Case>& cases, int rounds) {
  std::vector<int> mismatches(2, 0);
  auto work = [&](int id) {
    Dae::Workspace ws = dae.make_workspace();
    std::vector<double> r(dae.size()), values(dae.nnz());
    const int n = static_cast<int>(cases.size());
    for (int round = 0; round < rounds; ++round)
      for (int i = 0; i < n; ++i) {
        const Case& c = cases[id == 0 ? i : n - 1 - i];
        dae.residual(c.t, c.y.data(), c.yp.data(), r.data(), ws);
        dae.jacobian(c.t, c.cj, c.y.data(), c.yp.data(), values.data(), ws);
        mismatches[id] += !same_bits(r, c.r) + !same_bits(values, c.values);
      }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  return mismatches;
}

TEST(ReentrantDae, TwoThreadsMatchSerialBitForBitOnABeam) {
  // two segments of 20 elements: the joint between them and the dense balance rows are evaluated
  // too
  const test::Assembled a =
      test::assemble_named("ForceXZTorqueXZ", {{"nelm", 20.0}, {"segments", 2.0}});
  const Dae& dae = a.dae;
  const std::vector<Case> cases = serial_cases(dae, 12);
  const std::vector<int> mismatches = concurrent_mismatches(dae, cases, 20);
  EXPECT_EQ(mismatches[0], 0);
  EXPECT_EQ(mismatches[1], 0);
}

TEST(ReentrantDae, TwoThreadsMatchSerialBitForBitOnTheBareOde) {
  const test::Assembled beam = test::assemble_named("ForceXZTorqueXZ", {{"nelm", 20.0}});
  const std::unique_ptr<Model> ode = bare_linear_ode(*beam.model, beam.dae);
  const Dae dae = assemble(*ode);
  const std::vector<Case> cases = serial_cases(dae, 12);
  const std::vector<int> mismatches = concurrent_mismatches(dae, cases, 40);
  EXPECT_EQ(mismatches[0], 0);
  EXPECT_EQ(mismatches[1], 0);
}

// A Dae shares its Model's components: destroyed, the Model takes nothing the Dae evaluates with
// it. Under the sanitizers a use after free shows here; in any build the results must be the
// ones evaluated while the Model lived.
TEST(DaeLifetime, ADaeOutlivesItsModelAndEvaluatesAsBefore) {
  test::Assembled a = test::assemble_named("ForceXZTorqueXZ", {{"nelm", 4.0}});
  const Dae dae = std::move(a.dae);
  const std::vector<Case> before = serial_cases(dae, 3);
  a.model.reset();  // the Model is gone
  const std::vector<Case> after = serial_cases(dae, 3);
  for (std::size_t k = 0; k < before.size(); ++k) {
    EXPECT_TRUE(same_bits(before[k].r, after[k].r)) << "case " << k;
    EXPECT_TRUE(same_bits(before[k].values, after[k].values)) << "case " << k;
  }
}

}  // namespace
}  // namespace flexframe
