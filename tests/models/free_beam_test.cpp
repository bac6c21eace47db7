// FreeBeam: an undamped, unsupported beam, started bent and spinning, must conserve energy,
// linear momentum and angular momentum — the test that catches sign slips in the quadratic
// velocity terms of the floating frame of reference.
#include <gtest/gtest.h>

#include "flexframe/components/dyn_beam.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

struct Invariants {
  double energy;
  Vec3d momentum, angular_momentum;
};

/// Kinetic plus strain energy, momentum and angular momentum about the world origin, from the
/// body's invariants and its state (frame_a's motion, q, q̇).
Invariants conserved(const FlexibleInvariants& I, const test::Trajectory& tr, std::size_t k) {
  const int n = I.n;
  Eigen::VectorXd q(n), qd(n);
  for (int i = 0; i < n; ++i) {
    q(i) = tr("beam.q[" + std::to_string(i + 1) + "]", k);
    qd(i) = tr("beam.qd[" + std::to_string(i + 1) + "]", k);
  }
  const test::FrameState f = test::frame_state(tr, "beam.frame_a", k);
  const Vec3d &r = f.r, &v_w = f.v, &w = f.w;
  const Mat3d& T = f.T;
  const Vec3d v = T * v_w;                               // frame_a's velocity in frame_a
  const Vec3d St = I.U + I.Sbar * q, Sqd = I.Sbar * qd;  // ∫ρ·ū, ∫ρ·u̇
  Mat3d P, D;                                            // ∫ρ·ū_k·ū_l, ∫ρ·ū_k·u̇_l
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      P(a, b) = I.Ukl(a, b) + I.US[3 * a + b].dot(q) + I.US[3 * b + a].dot(q) +
                q.dot(I.Skl[3 * a + b] * q);
      D(a, b) = I.US[3 * a + b].dot(qd) + q.dot(I.Skl[3 * a + b] * qd);
    }
  const Mat3d J = Mat3d::Identity() * P.trace() - P;
  const Vec3d uxud(D(1, 2) - D(2, 1), D(2, 0) - D(0, 2), D(0, 1) - D(1, 0));  // ∫ρ·ū × u̇
  // point velocity in frame_a: v + ω × ū + u̇
  // (mff holds the torsional part of ½·q̇ᵀ·Mr·q̇; Jr, Gr the rest of the polar inertia)
  const double kinetic = 0.5 * I.m * v.squaredNorm() + v.dot(w.cross(St) + Sqd) +
                         0.5 * w.dot(J * w) + w.dot(uxud) + 0.5 * qd.dot(I.mff * qd) +
                         0.5 * w.dot(I.Jr * w) + w.dot(I.Gr * qd);
  const double strain = 0.5 * q.dot(I.K * q);
  const Vec3d p_a = I.m * v + w.cross(St) + Sqd;
  const Vec3d h_a = St.cross(v) + J * w + uxud + I.Jr * w + I.Gr * qd;  // about frame_a, in a
  return {kinetic + strain, T.transpose() * p_a,
          r.cross(T.transpose() * p_a) + T.transpose() * h_a};
}

TEST(FreeBeam, ConservesEnergyMomentumAndAngularMomentum) {
  auto a = test::assemble_named("FreeBeam");  // nelm 2 by default
  EXPECT_EQ(a.dae.structure().roots, std::vector<std::string>{"beam"});
  const auto& beam = dynamic_cast<const FlexibleBody&>(*a.model->find("beam"));
  // 1 s at rtol 1e-10; two elements keep the run short (every stiff mode is undamped and must
  // be followed) while exercising the inter-element coupling of all invariants
  SolverOptions o = test::tight(1.0, 1e-2);
  const auto tr = test::simulate_into_memory(a.dae, o);
  const Invariants c0 = conserved(beam.data().inv, tr, 0);
  double de = 0, dp = 0, dl = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const Invariants c = conserved(beam.data().inv, tr, k);
    de = std::max(de, std::abs(c.energy - c0.energy) / c0.energy);
    dp = std::max(dp, (c.momentum - c0.momentum).norm() / c0.momentum.norm());
    dl = std::max(dl,
                  (c.angular_momentum - c0.angular_momentum).norm() / c0.angular_momentum.norm());
  }
  // rtol 1e-10: conservation to 1e-6 relative; a wrong quadratic-velocity term shows at 1e-2
  EXPECT_LT(de, 1e-6);
  EXPECT_LT(dp, 1e-6);
  EXPECT_LT(dl, 1e-6);
}

}  // namespace
}  // namespace flexframe
