// Building and assembling a beam model takes heap memory linear in its number of elements: the
// beam's N × N invariants are banded and stored sparse, and the structure analysis (pattern,
// colouring, matching, BLT) works on the sparsity pattern. The test counts the bytes of every
// live heap block — operator new replaced, malloc, calloc, realloc and free wrapped at link time
// (-Wl,--wrap=..., tests/CMakeLists.txt) — so its numbers do not depend on the machine's load,
// and it runs under AddressSanitizer too.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "tests/support.hpp"

namespace {
std::atomic<long> g_live{0}, g_peak{0};  // bytes in live heap blocks, and their maximum

void count(void* p, int sign) {
  if (!p) return;
  const long now = g_live += sign * static_cast<long>(malloc_usable_size(p));
  for (long peak = g_peak.load(); now > peak && !g_peak.compare_exchange_weak(peak, now);) {
  }
}
}  // namespace

// GCC sees malloc in operator new and free in operator delete and warns of a mismatch that the
// replacement makes deliberate.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void __real_free(void* p);
void* __wrap_malloc(std::size_t size) {
  void* p = __real_malloc(size);
  count(p, +1);
  return p;
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  void* p = __real_calloc(n, size);
  count(p, +1);
  return p;
}
void* __wrap_realloc(void* p, std::size_t size) {
  count(p, -1);
  void* q = __real_realloc(p, size);
  count(q ? q : p, +1);  // a failed realloc keeps p
  return q;
}
void __wrap_free(void* p) {
  count(p, -1);
  __real_free(p);
}
}

void* operator new(std::size_t size) {
  if (void* p = std::malloc(size ? size : 1)) return p;  // std::malloc here is __wrap_malloc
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

/// Peak heap bytes, above what was live before, of building and assembling ForceXZTorqueXZ.
double assembly_peak_bytes(int nelm) {
  const long before = g_live.load();
  g_peak = before;
  {
    auto a = test::assemble_named("ForceXZTorqueXZ", {{"nelm", nelm}});
    // q and qd per dof, the frames' variables, the beam's 3 energies and the 2 loads' power
    EXPECT_EQ(a.dae.full_size(), 12 * nelm + 119);
    // for the solver, less 60: the clamp's and the World's 24 potentials and the open World
    // frame's 6 flows (constants), and the clamp's 6 flows (aliases of the beam's frame_a);
    // less 20 assignments: the two loads' 6 flows and power each, the tip's 6 flows (its sum)
    EXPECT_EQ(a.dae.size(), 12 * nelm + 39);
  }
  return static_cast<double>(g_peak.load() - before);
}

TEST(MemoryScaling, CounterSeesVectorsAndEigenMatrices) {
  const long before = g_live.load();
  {
    const std::vector<double> v(1000);                     // operator new
    const Eigen::VectorXd e(Eigen::VectorXd::Zero(1000));  // malloc
    EXPECT_GE(g_live.load() - before, 2 * 8000);
  }
  EXPECT_EQ(g_live.load(), before);  // and both are returned
}

TEST(MemoryScaling, AssemblyHeapGrowsLinearlyWithTheElementCount) {
  // 4× the elements: a linear cost grows 4× (3.99× now: 14.5 MB, 57.7 MB); one N × N double
  // matrix alone (288 MB at nelm 1000) would make it about 10×, the old dense invariants 16×
  const double at_250 = assembly_peak_bytes(250), at_1000 = assembly_peak_bytes(1000);
  EXPECT_LT(at_1000 / at_250, 5.0) << at_250 << " B at nelm 250, " << at_1000 << " B at 1000";
  // and the level itself, per element: 58 kB now (the Dual scratch of the residual, the
  // Jacobian entries, the tape); 100 kB leaves room for growth but not for a large N² term
  EXPECT_LT(at_1000 / 1000, 100e3) << at_1000 << " B at nelm 1000";
}

}  // namespace
}  // namespace flexframe
