// No heap allocation in the residual and Jacobian path: global operator new is replaced by a
// counting one, and the count must not move while residual() and jacobian() run. Eigen's dynamic
// temporaries bypass operator new (they call malloc), so the test also links with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc (tests/CMakeLists.txt) and counts those calls
// from flexframe's code.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// GCC sees malloc in operator new and free in operator delete and warns of a mismatch that the
// replacement makes deliberate.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void* __wrap_malloc(std::size_t size) {
  ++g_allocations;
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  ++g_allocations;
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {
  ++g_allocations;
  return __real_realloc(p, size);
}
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace flexframe {
namespace {

TEST(AllocationCounter, SeesAnAllocation) {
  const long before = g_allocations.load();
  auto* v = new std::vector<double>(100);
  EXPECT_GE(g_allocations.load() - before, 2);  // the vector and its buffer
  delete v;
}

TEST(AllocationCounter, SeesAnEigenTemporary) {
  const Eigen::MatrixXd m = Eigen::MatrixXd::Ones(3, 100);
  const long before = g_allocations.load();
  const Eigen::RowVectorXd row = m.row(1);  // a dynamic copy: malloc, not operator new
  EXPECT_GE(g_allocations.load() - before, 1);
  EXPECT_EQ(row.size(), 100);
}

class AllocationFree : public ::testing::TestWithParam<const char*> {};

TEST_P(AllocationFree, ResidualAndJacobian) {
  auto a = test::assemble_named(GetParam());
  auto ws = a.dae.make_workspace();
  std::vector<double> y = a.dae.start(), yp(a.dae.size(), 0.1), r(a.dae.size()),
                      values(a.dae.nnz());
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    a.dae.residual(0.1 * k, y.data(), yp.data(), r.data(), ws);
    a.dae.jacobian(0.1 * k, 100.0, y.data(), yp.data(), values.data(), ws);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(AllModels, AllocationFree,
                         ::testing::Values("Pendulum", "FreeFall", "SlidingMass", "ForceXZTorqueXZ",
                                           "FreeBeam", "SpinUpBeam", "StiffBeamTipLoad"));

}  // namespace
}  // namespace flexframe
