// Component residuals at known states: each must vanish where the physics says it should, and
// only there.
#include <gtest/gtest.h>

#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/core/errors.hpp"

namespace flexframe {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Local variables of one component, with named access, and its residual.
class Local {
 public:
  Local(Component& c, bool root = false) : c_(c) {
    c_.prepare(root, Vec3d(0, -9.81, 0));
    y_.assign(c_.n_local(), 0.0);
    yp_.assign(c_.n_local(), 0.0);
    for (const Frame* f : c_.frames())
      for (int i = 0; i < 3; ++i) y_[f->local() + FrameLayout::T + 4 * i] = 1.0;
  }
  double& operator[](const std::string& name) {
    for (int i = 0; i < c_.n_local(); ++i)
      if (c_.local_name(i) == name) return y_[i];
    ADD_FAILURE() << "no local variable " << name;
    return dummy_;
  }
  void set(const std::string& prefix, const Vec3d& v) {
    for (int i = 0; i < 3; ++i) (*this)[prefix + "[" + std::to_string(i + 1) + "]"] = v(i);
  }
  void set_T(const std::string& frame, const Mat3d& T) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        (*this)[frame + ".R.T[" + std::to_string(i + 1) + "," + std::to_string(j + 1) + "]"] =
            T(i, j);
  }
  double max_residual(double t = 0.0) {
    std::vector<double> r(c_.n_equations());
    Eval<double> x(y_.data(), yp_.data(), t);
    Residual<double> res(r.data());
    c_.residual(x, res);
    double m = 0.0;
    for (double e : r) m = std::max(m, std::abs(e));
    return m;
  }

 private:
  Component& c_;
  std::vector<double> y_, yp_;
  double dummy_ = 0.0;
};

TEST(RevoluteResidual, QuarterTurnAboutZ) {
  Revolute::Params p;
  p.axis.drive = TimeFunction::constant(2.0);  // the axis law then says tau = 2
  Revolute rev("rev", p);
  Local x(rev);
  x["phi"] = kPi / 2;
  const Mat3d T_rel = planar_rotation<double>(Vec3d(0, 0, 1), kPi / 2);
  x.set_T("frame_b", T_rel);
  // frame_b is turned a quarter about z: its x axis is frame_a's y axis, its y axis is −x
  // (so T_relᵀ maps (1, 0, 0)_b to (0, 1, 0)_a and (0, 1, 0)_b to (−1, 0, 0)_a)
  const Vec3d f_b(1.0, 0.0, 0.5), t_b(0.0, 3.0, -2.0);
  x.set("frame_b.f", f_b);
  x.set("frame_b.t", t_b);
  x.set("frame_a.f", Vec3d(0.0, -1.0, -0.5));  // −T_relᵀ·f_b
  x.set("frame_a.t", Vec3d(3.0, 0.0, 2.0));    // −T_relᵀ·t_b
  x["tau"] = 2.0;                              // −n·t_b
  EXPECT_LT(x.max_residual(), 1e-15);
  x.set("frame_a.t", -t_b);  // as if T_rel were left out
  EXPECT_GT(x.max_residual(), 1.0);
  x.set("frame_a.t", Vec3d(3.0, 0.0, 2.0));
  x["tau"] = 2.1;
  EXPECT_GT(x.max_residual(), 0.09);
}

TEST(RigidBodyResidual, BodyAtRestCarriesItsWeight) {
  RigidBody::Params p;
  p.mass.m = 3.0;
  p.mass.r_CM = Vec3d(0.5, 0, 0);
  RigidBody body("body", p);
  Local x(body);
  // frame_a holds the body up: f = −m·g = (0, 29.43, 0); torque about frame_a = r_CM × f
  x.set("frame_a.f", Vec3d(0, 29.43, 0));
  x.set("frame_a.t", Vec3d(0.5, 0, 0).cross(Vec3d(0, 29.43, 0)));
  EXPECT_LT(x.max_residual(), 1e-13);
}

TEST(RigidBodyResidual, CentripetalForceOfASpinningOffsetMass) {
  RigidBody::Params p;
  p.mass.m = 2.0;
  p.mass.r_CM = Vec3d(1.5, 0, 0);
  p.mass.I = Mat3d::Zero();
  RigidBody body("body", p);
  Local x(body);
  x.set("frame_a.w", Vec3d(0, 0, 4.0));
  // the frame's origin accelerates upwards at g, cancelling gravity; f = −m·ω²·r toward the axis
  x.set("frame_a.a_0", Vec3d(0, -9.81, 0));
  x.set("frame_a.f", Vec3d(-2.0 * 16.0 * 1.5, 0, 0));
  // the CM moves at ω·r = 6 m/s: E_kin = ½·m·6² = 36 J; it sits level with frame_a: E_pot = 0
  x["E_kin"] = 36.0;
  EXPECT_LT(x.max_residual(), 1e-12);
}

TEST(FixedTranslationResidual, LeverArmTorque) {
  FixedTranslation rod("rod", FixedTranslation::Params{Vec3d(1, 0, 0)});
  Local x(rod);
  x.set("frame_b.r_0", Vec3d(1, 0, 0));
  x.set("frame_b.f", Vec3d(0, -1, 0));
  x.set("frame_a.f", Vec3d(0, 1, 0));
  x.set("frame_a.t", Vec3d(0, 0, 1));  // −r_AB × f_b = −(1,0,0) × (0,−1,0) = (0,0,1)
  EXPECT_LT(x.max_residual(), 1e-15);
}

TEST(LoadResidual, WorldForceIsResolvedInTheTurnedFrame) {
  WorldForce::Params p;
  p.value = {TimeFunction::constant(1.0), TimeFunction::constant(2.0),
             TimeFunction::step(3.0, 0.5)};
  WorldForce force("force", p);
  Local x(force);
  const Mat3d T = axis_rotation(Vec3d(1, 2, 3), 0.9);
  x.set_T("frame_b", T);
  x.set("frame_b.f", -(T * Vec3d(1, 2, 0)));
  EXPECT_LT(x.max_residual(0.2), 1e-15);  // before the step
  x.set("frame_b.f", -(T * Vec3d(1, 2, 3)));
  EXPECT_LT(x.max_residual(0.7), 1e-15);  // after it
}

TEST(LoadResidual, FrameTorqueActsInItsOwnFrame) {
  FrameTorque::Params p;
  p.value = {TimeFunction::sine(2.0, 1.0), TimeFunction(), TimeFunction()};
  FrameTorque torque("torque", p);
  Local x(torque);
  x.set_T("frame_b", axis_rotation(Vec3d(0, 1, 0), 1.0));  // orientation does not matter
  x.set("frame_b.t", Vec3d(-2.0, 0, 0));                   // τ(0.25 s) = 2·sin(π/2)
  EXPECT_LT(x.max_residual(0.25), 1e-15);
  // turning at w = (3, 1, 0) rad/s in frame_b, the torque (2, 0, 0) N·m delivers τ·w = 6 W
  x.set("frame_b.w", Vec3d(3.0, 1.0, 0));
  x["power"] = 6.0;
  EXPECT_LT(x.max_residual(0.25), 1e-14);
}

TEST(TimeFunctions, DerivativesAreExact) {
  const auto s = TimeFunction::sine(0.1, 10.0, 0.3, 0.05);
  const double t = 0.0123, h = 1e-5;
  EXPECT_NEAR(s.first(t), (s.value(t + h) - s.value(t - h)) / (2 * h), 1e-6);
  EXPECT_NEAR(s.second(t), (s.first(t + h) - s.first(t - h)) / (2 * h), 1e-3);
  const auto r = TimeFunction::ramp(2.0, 4.0, 1.0);
  EXPECT_DOUBLE_EQ(r.value(3.0), 1.0);
  EXPECT_DOUBLE_EQ(r.first(3.0), 0.5);
  EXPECT_DOUBLE_EQ(r.value(9.0), 2.0);
  EXPECT_THROW(TimeFunction::ramp(1.0, 0.0), ParameterError);
}

TEST(TimeFunctions, SpinUpDerivativesAreExactAndContinuousAtItsEnd) {
  const double Omega = 6.0, T = 15.0;
  const auto f = TimeFunction::spin_up(Omega, T);
  // central differences, h = 1e-4 s: truncation ~ h²·f⁽⁴⁾/6 ~ 1e-8·(Ω/T)(2π/T)² ≈ 1e-9 and
  // rounding ~ 1e-16·|f|/h ≈ 1e-10 (|f| <= 75 rad), so 1e-7 is two decades above both
  const double h = 1e-4;
  for (double t : {0.3, 2.0, 7.5, 11.1, 14.9, 15.3, 20.0}) {
    EXPECT_NEAR(f.first(t), (f.value(t + h) - f.value(t - h)) / (2 * h), 1e-7) << t;
    EXPECT_NEAR(f.second(t), (f.first(t + h) - f.first(t - h)) / (2 * h), 1e-7) << t;
  }
  // the closed forms at the ends: at rest at 0, at Ω with no acceleration and Ω·T/2 turned at T
  EXPECT_EQ(f.value(0.0), 0.0);
  EXPECT_EQ(f.first(0.0), 0.0);
  EXPECT_EQ(f.second(0.0), 0.0);
  EXPECT_NEAR(f.value(T), Omega * T / 2, 1e-13);
  EXPECT_NEAR(f.first(T), Omega, 1e-13);
  EXPECT_NEAR(f.second(T), 0.0, 1e-13);
  EXPECT_NEAR(f.second(T / 2), 2 * Omega / T, 1e-15);  // the peak acceleration, (Ω/T)·2
  // continuity across T: the two branches meet in value, rate and acceleration (1e-12: one
  // rounding of the branch formulas, whose terms are of size Ω·T = 90)
  const double e = 1e-9;
  EXPECT_NEAR(f.value(T - e), f.value(T + e), 2 * Omega * e + 1e-12);
  EXPECT_NEAR(f.first(T - e), f.first(T + e), 1e-12);
  EXPECT_NEAR(f.second(T - e), f.second(T + e), 1e-12);
  std::vector<double> bp;
  f.breakpoints(bp);
  ASSERT_EQ(bp.size(), 1u);
  EXPECT_EQ(bp[0], T);
  EXPECT_FALSE(f.jumps());
  EXPECT_THROW(TimeFunction::spin_up(1.0, 0.0), ParameterError);
}

}  // namespace
}  // namespace flexframe
