// No heap allocation in the residual and Jacobian path: global operator new is replaced by a
// counting one, and the count must not move while residual() and jacobian() run. Eigen's dynamic
// temporaries bypass operator new (they call malloc), so the test also links with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc (tests/CMakeLists.txt) and counts those calls
// from flexframe's code.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_rotation.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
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

TEST(AllocationFreeComponents, FixedRotationAndFixedTranslation) {
  // no named model holds them: a pendulum with both between its hinge and its body
  Model m;
  auto& world = m.add<World>("world");
  auto& hinge = m.add<Revolute>("hinge");
  auto& offset = m.add<FixedTranslation>("offset", FixedTranslation::Params{Vec3d(0.3, 0, 0)});
  auto& turn =
      m.add<FixedRotation>("turn", FixedRotation::Params{Vec3d(0, -0.2, 0.1), Vec3d(1, 1, 0), 0.6});
  auto& body = m.add<RigidBody>("body", RigidBody::Params{});
  m.connect(world.frame_b, hinge.frame_a);
  m.connect(hinge.frame_b, offset.frame_a);
  m.connect(offset.frame_b, turn.frame_a);
  m.connect(turn.frame_b, body.frame_a);
  const Dae dae = assemble(m);
  auto ws = dae.make_workspace();
  std::vector<double> y = dae.start(), yp(dae.size(), 0.1), r(dae.size()), values(dae.nnz());
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    dae.residual(0.1 * k, y.data(), yp.data(), r.data(), ws);
    dae.jacobian(0.1 * k, 100.0, y.data(), yp.data(), values.data(), ws);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(AllModels, AllocationFree,
                         ::testing::Values("Pendulum", "FreeFall", "SlidingMass", "ForceXZTorqueXZ",
                                           "FreeBeam", "SpinUpBeam", "StiffBeamTipLoad"));

}  // namespace
}  // namespace flexframe
