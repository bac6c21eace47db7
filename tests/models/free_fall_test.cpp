// FreeFall: a tumbling free body against the closed form — parabolic flight of the centre of
// mass, constant angular momentum in world and constant rotational energy.
#include <gtest/gtest.h>

#include "tests/support.hpp"

namespace flexframe {
namespace {

TEST(FreeFall, FollowsTheParabolaAndConservesAngularMomentum) {
  auto a = test::assemble_named("FreeFall");
  const auto& p = find_model("FreeFall").params;
  auto param = [&](const std::string& n) {
    for (const auto& s : p)
      if (s.name == n) return s.value;
    ADD_FAILURE() << n;
    return 0.0;
  };
  SolverOptions o;
  o.t_end = 2.0;
  o.dt_out = 1e-2;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const auto tr = test::simulate_into_memory(a.dae, o);
  const Vec3d v0(param("vx"), param("vy"), param("vz")), g(0, -9.81, 0);
  const Mat3d I = Vec3d(param("Ixx"), param("Iyy"), param("Izz")).asDiagonal();
  Vec3d L0 = Vec3d::Zero();
  double e0 = 0.0, worst_r = 0.0, worst_L = 0.0, worst_e = 0.0, worst_q = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const test::FrameState f = test::frame_state(tr, "body.frame_a", k);
    const Vec3d &r = f.r, &w = f.w;
    const Mat3d& T = f.T;
    double q2 = 0.0;
    for (int i = 1; i <= 4; ++i) q2 += std::pow(tr("body.Q[" + std::to_string(i) + "]", k), 2);
    const Vec3d L = T.transpose() * (I * w);  // about the centre of mass, resolved in world
    const double e = 0.5 * w.dot(I * w);
    if (k == 0) {
      L0 = L;
      e0 = e;
    }
    worst_r = std::max(worst_r, (r - (v0 * t + 0.5 * g * t * t)).norm());
    worst_L = std::max(worst_L, (L - L0).norm() / L0.norm());
    worst_e = std::max(worst_e, std::abs(e - e0) / e0);
    worst_q = std::max(worst_q, std::abs(q2 - 1.0));
  }
  // rtol 1e-10 on states of order 1–10 over 2 s; the middle-axis spin is unstable, so allow 1e-7
  EXPECT_LT(worst_r, 1e-8);
  EXPECT_LT(worst_L, 1e-7);
  EXPECT_LT(worst_e, 1e-7);
  EXPECT_LT(worst_q, 1e-7);
}

}  // namespace
}  // namespace flexframe
