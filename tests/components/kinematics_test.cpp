// Each kinematic level of every component against central differences of the level below:
// v_0 = d r_0/dt, skew(w) = T·Ṫᵀ, a_0 = d v_0/dt, z = d w/dt, for the frame a component's
// kinematic equations determine — in both directions for the joints (the same residual must serve
// a tree rooted at frame_b).
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"

namespace flexframe {
namespace {

struct Motion {
  Vec3d r, v, a;
  Mat3d T;
  Vec3d w, z;
};

/// A smooth motion with exact derivatives: translation along a space curve, orientation
/// T = P(n2, β)·P(n1, α) (turn α about n1, then β about the turned n2).
Motion reference_motion(double t) {
  Motion m;
  m.r = Vec3d(std::sin(t), std::cos(2 * t), 0.3 * t * t);
  m.v = Vec3d(std::cos(t), -2 * std::sin(2 * t), 0.6 * t);
  m.a = Vec3d(-std::sin(t), -4 * std::cos(2 * t), 0.6);
  const Vec3d n1 = Vec3d(0.2, 1.0, -0.4).normalized(), n2 = Vec3d(1.0, -0.3, 0.5).normalized();
  const double al = 0.7 * t + 0.2, ald = 0.7, aldd = 0.0;
  const double be = 0.5 * std::sin(1.3 * t), bed = 0.65 * std::cos(1.3 * t),
               bedd = -0.845 * std::sin(1.3 * t);
  const Mat3d P2 = planar_rotation<double>(n2, be);
  m.T = P2 * planar_rotation<double>(n1, al);
  const Vec3d w1 = P2 * n1 * ald;
  m.w = w1 + n2 * bed;
  m.z = P2 * n1 * aldd + n2 * bedd + w1.cross(n2) * bed;
  return m;
}

/// q(t) = 0.4·sin(1.7t) + 0.2 and its derivatives, for joint coordinates.
Vec3d coordinate(double t) {
  return Vec3d(0.4 * std::sin(1.7 * t) + 0.2, 0.68 * std::cos(1.7 * t), -1.156 * std::sin(1.7 * t));
}

/// Fourth-order central difference of f at t.
template <class F>
auto derivative(const F& f, double t, double h = 1e-3) {
  return ((f(t - 2 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2 * h)) / (12 * h)).eval();
}

Vec3d angular_velocity_from(const std::function<Mat3d(double)>& T, double t) {
  const Mat3d Td = derivative(T, t);
  return unskew<double>(Mat3d(T(t) * Td.transpose()));
}

/// Holds one component's local vectors and solves its kinematic equations for chosen frames.
class Harness {
 public:
  Harness(Component& c, bool root) : c_(c) {
    c_.prepare(root, Vec3d(0, -9.81, 0));
    y_.assign(c_.n_local(), 0.0);
    yp_.assign(c_.n_local(), 0.0);
    scratch_ = std::make_unique<ComponentScratch<double>>(c_);  // sized after prepare()
  }
  void set(const Frame& f, const Motion& m) {
    double* p = y_.data() + f.local();
    for (int i = 0; i < 3; ++i) {
      p[FrameLayout::r_0 + i] = m.r(i);
      p[FrameLayout::v_0 + i] = m.v(i);
      p[FrameLayout::a_0 + i] = m.a(i);
      p[FrameLayout::w + i] = m.w(i);
      p[FrameLayout::z + i] = m.z(i);
      for (int j = 0; j < 3; ++j) p[FrameLayout::T + 3 * i + j] = m.T(i, j);
    }
  }
  void set_internal(const std::string& name, double value, double derivative = 0.0) {
    for (int k = 0; k < c_.n_internal(); ++k)
      if (c_.variables()[k].name == name) {
        const int l = static_cast<int>(c_.frames().size()) * FrameLayout::size + k;
        y_[l] = value;
        yp_[l] = derivative;
        return;
      }
    ADD_FAILURE() << "no internal variable " << name;
  }
  /// Newton (finite-difference Jacobian) on the kinematic equations for the potentials of
  /// `unknown`.
  std::vector<Motion> solve(const std::vector<const Frame*>& unknown, double t) {
    std::vector<int> rows, cols;
    for (const EqBlock& b : c_.equation_blocks())
      if (b.kind == EqKind::kKinematic)
        for (int i = 0; i < b.count; ++i) rows.push_back(b.offset + i);
    for (const Frame* f : unknown)
      for (int j = 0; j < FrameLayout::potentials; ++j) cols.push_back(f->local() + j);
    EXPECT_EQ(rows.size(), cols.size());
    const int n = static_cast<int>(cols.size());
    for (const Frame* f : unknown)  // start from the identity orientation
      for (int i = 0; i < 3; ++i) y_[f->local() + FrameLayout::T + 4 * i] = 1.0;
    Eigen::MatrixXd J(n, n);
    for (int it = 0; it < 12; ++it) {
      const Eigen::VectorXd r0 = residual(rows, t);
      for (int j = 0; j < n; ++j) {
        const double h = 1e-7;
        y_[cols[j]] += h;
        const Eigen::VectorXd rp = residual(rows, t);
        y_[cols[j]] -= 2 * h;
        const Eigen::VectorXd rm = residual(rows, t);
        y_[cols[j]] += h;
        J.col(j) = (rp - rm) / (2 * h);
      }
      const Eigen::VectorXd du = J.fullPivLu().solve(-r0);
      for (int j = 0; j < n; ++j) y_[cols[j]] += du(j);
    }
    EXPECT_LT(residual(rows, t).cwiseAbs().maxCoeff(), 1e-12);
    std::vector<Motion> out;
    for (const Frame* f : unknown) out.push_back(frame(*f));
    return out;
  }
  Motion frame(const Frame& f) const {
    Eval<double> x(y_.data(), yp_.data(), 0.0);
    return {x.r_0(f), x.v_0(f), x.a_0(f), x.T(f), x.w(f), x.z(f)};
  }

 private:
  Eigen::VectorXd residual(const std::vector<int>& rows, double t) {
    std::vector<double> r(c_.n_equations());
    Eval<double> x(y_.data(), yp_.data(), t, scratch_->get());
    Residual<double> res(r.data());
    c_.residual(x, res);
    Eigen::VectorXd out(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) out(i) = r[rows[i]];
    return out;
  }
  Component& c_;
  std::vector<double> y_, yp_;
  std::unique_ptr<ComponentScratch<double>> scratch_;
};

/// Checks the levels of the motion produced by `solve_at(t)` against differences of the level
/// below.
void expect_consistent_levels(const std::function<Motion(double)>& solve_at, double t) {
  const Motion m = solve_at(t);
  auto r = [&](double s) { return solve_at(s).r; };
  auto v = [&](double s) { return solve_at(s).v; };
  auto T = [&](double s) { return solve_at(s).T; };
  auto w = [&](double s) { return solve_at(s).w; };
  // fourth-order differences with h = 1e-3: truncation ~1e-12, rounding ~1e-12; 1e-8 is safe
  EXPECT_LT((derivative(r, t) - m.v).norm(), 1e-8) << "v_0 is not d r_0/dt";
  EXPECT_LT((derivative(v, t) - m.a).norm(), 1e-8) << "a_0 is not d v_0/dt";
  EXPECT_LT((angular_velocity_from(T, t) - m.w).norm(), 1e-8) << "w does not match Ṫ";
  EXPECT_LT((derivative(w, t) - m.z).norm(), 1e-8) << "z is not d w/dt";
  EXPECT_LT((m.T * m.T.transpose() - Mat3d::Identity()).norm(), 1e-12) << "T is not orthogonal";
}

constexpr double kTimes[] = {0.0, 0.37, 1.9};

TEST(ReferenceMotion, IsItselfConsistent) {
  for (double t : kTimes) expect_consistent_levels(reference_motion, t);
}

Revolute::Params revolute_params() {
  Revolute::Params p;
  p.n = Vec3d(0.3, -0.5, 1.0);
  return p;
}
Prismatic::Params prismatic_params() {
  Prismatic::Params p;
  p.n = Vec3d(0.6, 0.8, -0.2);
  return p;
}

/// Solves `unknown` with `known` moving along the reference motion and the joint coordinate q(t).
template <class C, class P>
Motion joint_solution(const P& params, bool forward, double t) {
  C joint("joint", params);
  Harness h(joint, false);
  const Vec3d q = coordinate(t);
  const auto& names = joint.variables();
  h.set_internal(names[0].name, q(0), q(1));
  h.set_internal(names[1].name, q(1), q(2));
  h.set_internal(names[2].name, q(2));
  h.set(forward ? joint.frame_a : joint.frame_b, reference_motion(t));
  return h.solve({forward ? &joint.frame_b : &joint.frame_a}, t)[0];
}

TEST(RevoluteKinematics, FrameBLevelsAreConsistent) {
  for (double t : kTimes)
    expect_consistent_levels(
        [](double s) { return joint_solution<Revolute>(revolute_params(), true, s); }, t);
}

TEST(RevoluteKinematics, FrameALevelsAreConsistentWhenRootedAtFrameB) {
  for (double t : kTimes)
    expect_consistent_levels(
        [](double s) { return joint_solution<Revolute>(revolute_params(), false, s); }, t);
}

TEST(PrismaticKinematics, FrameBLevelsAreConsistent) {
  for (double t : kTimes)
    expect_consistent_levels(
        [](double s) { return joint_solution<Prismatic>(prismatic_params(), true, s); }, t);
}

TEST(PrismaticKinematics, FrameALevelsAreConsistentWhenRootedAtFrameB) {
  for (double t : kTimes)
    expect_consistent_levels(
        [](double s) { return joint_solution<Prismatic>(prismatic_params(), false, s); }, t);
}

/// A DynBeam's frame_b with frame_a on the reference motion and every deformation dof moving as
/// q_i(t) = a_i·sin(ω_i·t + φ_i), large enough (tip rotations up to 0.4 rad) that the Cardan
/// chain's nonlinear terms show: frame_b's three levels must be derivatives of each other.
Motion beam_solution(int segments, double t) {
  DynBeam::Params p;
  p.beam.nelm = 2;
  p.segments = segments;
  DynBeam beam("beam", p);
  Harness h(beam, false);
  const std::string prefix = segments > 1 ? "segment[" : "";
  for (int s = 1; s <= segments; ++s) {
    const std::string seg = segments > 1 ? prefix + std::to_string(s) + "]." : "";
    for (int i = 1; i <= 12; ++i) {
      const double a = (i % 6 >= 3 || i % 6 == 0 ? 0.4 : 0.05) / segments, w = 0.9 + 0.13 * i,
                   ph = 0.3 * i + s;
      const double q = a * std::sin(w * t + ph), qd = a * w * std::cos(w * t + ph),
                   qdd = -a * w * w * std::sin(w * t + ph);
      h.set_internal(seg + "q[" + std::to_string(i) + "]", q, qd);
      h.set_internal(seg + "qd[" + std::to_string(i) + "]", qd, qdd);
    }
  }
  h.set(beam.frame_a, reference_motion(t));
  std::vector<const Frame*> unknown{&beam.frame_b};
  return h.solve(unknown, t)[0];
}

TEST(DynBeamKinematics, FrameBLevelsAreConsistent) {
  for (double t : kTimes) expect_consistent_levels([](double s) { return beam_solution(1, s); }, t);
}

TEST(FixedTranslationKinematics, BothDirectionsAreConsistent) {
  for (bool forward : {true, false})
    for (double t : kTimes)
      expect_consistent_levels(
          [forward](double s) {
            FixedTranslation rod("rod", FixedTranslation::Params{Vec3d(0.4, -1.2, 0.7)});
            Harness h(rod, false);
            h.set(forward ? rod.frame_a : rod.frame_b, reference_motion(s));
            return h.solve({forward ? &rod.frame_b : &rod.frame_a}, s)[0];
          },
          t);
}

/// A rigid body as root: its states follow the reference motion, frame_a comes out.
template <class B>
std::vector<Motion> root_solution(B& body, double t) {
  Harness h(body, true);
  const Motion m = reference_motion(t);
  Vec4<double> q = T_to_quaternion(m.T);
  if (q(3) < 0) q = -q;  // one sign throughout, so that Q(t) is smooth
  const Vec4<double> qd = quaternion_rate<double>(q, m.w);
  const char* xyz[] = {"[1]", "[2]", "[3]", "[4]"};
  for (int i = 0; i < 3; ++i) {
    h.set_internal(std::string("r_0") + xyz[i], m.r(i), m.v(i));
    h.set_internal(std::string("v_0") + xyz[i], m.v(i), m.a(i));
    h.set_internal(std::string("w_a") + xyz[i], m.w(i), m.z(i));
  }
  for (int i = 0; i < 4; ++i) h.set_internal(std::string("Q") + xyz[i], q(i), qd(i));
  std::vector<const Frame*> unknown(body.frames().begin(), body.frames().end());
  return h.solve(unknown, t);
}

TEST(RigidBodyKinematics, RootFrameFollowsTheRigidStates) {
  for (double t : kTimes) {
    expect_consistent_levels(
        [](double s) {
          RigidBody body("body");
          return root_solution(body, s)[0];
        },
        t);
    RigidBody body("body");
    const Motion m = root_solution(body, t)[0], ref = reference_motion(t);
    EXPECT_LT((m.T - ref.T).norm(), 1e-12);
    EXPECT_LT((m.r - ref.r).norm(), 1e-12);
  }
}

TEST(BodyShapeKinematics, RootedBodyShapeMovesBothFramesConsistently) {
  for (int which = 0; which < 2; ++which)
    for (double t : kTimes)
      expect_consistent_levels(
          [which](double s) {
            BodyShape::Params p;
            p.r_AB = Vec3d(0.5, 0.1, -0.3);
            BodyShape body("shape", p);
            return root_solution(body, s)[which];
          },
          t);
}

TEST(FixedKinematics, HeldFrameIsAtRest) {
  Fixed::Params p{Vec3d(1, 2, 3), axis_rotation(Vec3d(1, 1, 0), 0.4)};
  Fixed fixed("fixed", p);
  Harness h(fixed, false);
  const Motion m = h.solve({&fixed.frame_b}, 0.5)[0];
  EXPECT_LT((m.r - p.r).norm(), 1e-14);
  EXPECT_LT((m.T - p.T).norm(), 1e-14);
  EXPECT_EQ(m.v.norm() + m.w.norm() + m.a.norm() + m.z.norm(), 0.0);
}

}  // namespace
}  // namespace flexframe
