// The assembler: refusals with messages that name what is wrong, and the structure report.
#include "flexframe/core/assembler.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string assembly_error(Model& m) {
  try {
    assemble(m, "test");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Assembler, PendulumStructureHasTwoStatesAndIndexOne) {
  auto a = test::assemble_named("Pendulum");
  const StructureReport& s = a.dae.structure();
  EXPECT_EQ(s.states, (std::vector<std::string>{"rev.phi", "rev.w"}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.n_unknowns, s.n_equations);
  EXPECT_TRUE(s.roots.empty());
  // 3 components: 24 + 24 + 0 kinematic; 2 nodes × 6 connection sums
  EXPECT_EQ(s.n_kinematic, 48);
  EXPECT_EQ(s.n_connection, 12);
  EXPECT_THAT(s.to_text(), AllOf(HasSubstr("states: rev.phi rev.w"), HasSubstr("index: 1")));
}

TEST(Assembler, FreeBodyBecomesTheRootOfItsTree) {
  auto a = test::assemble_named("FreeFall");
  EXPECT_EQ(a.dae.structure().roots, std::vector<std::string>{"body"});
  EXPECT_EQ(a.dae.structure().states.size(), 13u);  // r_0, Q, v_0, w_a
}

TEST(Assembler, UnconnectedFrameIsRefusedByName) {
  Model m;
  auto& world = m.add<World>("world");
  auto& rev = m.add<Revolute>("rev");
  m.connect(world.frame_b, rev.frame_a);
  EXPECT_THAT(assembly_error(m), AllOf(HasSubstr("rev.frame_b"), HasSubstr("not connected")));
}

/// A test component that declares an internal variable but no equation for it.
class Dangling : public ComponentBase<Dangling> {
 public:
  explicit Dangling(const std::string& name) : ComponentBase(name) { edge(frame_a, frame_b); }
  const char* type() const override { return "Dangling"; }
  Frame frame_a{this, "frame_a"}, frame_b{this, "frame_b"};
  template <class S>
  void equations(const Eval<S>& x, Residual<S>& r) const {
    // a rigid connection that forgets its torque balance and has a loose coordinate x
    for (int i = 0; i < 3; ++i) {
      r(kin_.r_0, i) = x.r_0(frame_b)(i) - x.r_0(frame_a)(i);
      r(kin_.v_0, i) = x.v_0(frame_b)(i) - x.v_0(frame_a)(i);
      r(kin_.a_0, i) = x.a_0(frame_b)(i) - x.a_0(frame_a)(i);
      r(kin_.w, i) = x.w(frame_b)(i) - x.w(frame_a)(i);
      r(kin_.z, i) = x.z(frame_b)(i) - x.z(frame_a)(i);
      r(f_, i) = x.f(frame_a)(i) + x.f(frame_b)(i) + 0.0 * x(loose_);
    }
    r.set(kin_.T, Mat3<S>(x.T(frame_b) - x.T(frame_a)));
  }

 private:
  void declare(Declaration& d) override {
    kin_ = declare_frame_equations(d, "kin");
    f_ = d.equations("flow.f", 3, EqKind::kFlow);
    loose_ = d.variable("x", "1", 0.0);
  }
  FrameEqs kin_;
  Eqs f_;
  Var loose_;
};

TEST(Assembler, StructurallySingularModelNamesComponentsAndVariables) {
  Model m;
  auto& world = m.add<World>("world");
  auto& bad = m.add<Dangling>("bad");
  auto& body = m.add<RigidBody>("body");
  m.connect(world.frame_b, bad.frame_a);
  m.connect(bad.frame_b, body.frame_a);
  EXPECT_THAT(assembly_error(m), AllOf(HasSubstr("structurally singular"), HasSubstr("bad"),
                                       HasSubstr("bad.x"), HasSubstr("frame_a.t")));
}

TEST(Assembler, MasslessJointDrivenByATorqueIsRefusedAsHigherIndex) {
  // Nothing with inertia sits on the joint: the torque is given twice (by the load and by the
  // joint's axis law), so that the angle would have to be found by differentiating them.
  Model m;
  auto& world = m.add<World>("world");
  auto& rev = m.add<Revolute>("rev");
  auto& torque = m.add<WorldTorque>("torque", WorldTorque::Params{});
  m.connect(world.frame_b, rev.frame_a);
  m.connect(rev.frame_b, torque.frame_b);
  const std::string e = assembly_error(m);
  EXPECT_THAT(e, AllOf(HasSubstr("structural index 2"), HasSubstr("rev.axis_law"),
                       HasSubstr("torque.flow.t")));
}

// Closed loops: tests/models/loops_test.cpp.

TEST(Assembler, TreeWithoutGroundOrFreeBodyIsRefused) {
  Model m;
  m.add<World>("world");
  auto& rev = m.add<Revolute>("rev");
  auto& f1 = m.add<WorldForce>("f1", WorldForce::Params{});
  auto& f2 = m.add<WorldForce>("f2", WorldForce::Params{});
  m.connect(rev.frame_a, f1.frame_b);
  m.connect(rev.frame_b, f2.frame_b);
  EXPECT_THAT(assembly_error(m),
              AllOf(HasSubstr("f1"), HasSubstr("f2"), HasSubstr("rev"), HasSubstr("World")));
}

TEST(Assembler, NamesAreCheckedWhenComponentsAreAdded) {
  Model m;
  m.add<World>("world");
  EXPECT_THROW(m.add<World>("world"), ModelError);
  EXPECT_THROW(m.add<Revolute>("2rev"), ModelError);
  EXPECT_THROW(m.add<Revolute>("a.b"), ModelError);
}

TEST(Assembler, SecondWorldAndForeignFramesAreRefused) {
  Model m, other;
  auto& w1 = m.add<World>("w1");
  m.add<World>("w2");
  EXPECT_THAT(assembly_error(m), HasSubstr("second World"));
  auto& stray = other.add<RigidBody>("stray");
  EXPECT_THROW(m.connect(w1.frame_b, stray.frame_a), ModelError);
}

TEST(Assembler, ParameterErrorsNameComponentAndParameter) {
  Model m;
  auto& world = m.add<World>("world");
  Revolute::Params bad;
  bad.n = Vec3d::Zero();
  auto& rev = m.add<Revolute>("hinge", bad);
  RigidBody::Params heavy;
  heavy.mass.m = -2.0;
  auto& body = m.add<RigidBody>("bob", heavy);
  m.connect(world.frame_b, rev.frame_a);
  m.connect(rev.frame_b, body.frame_a);
  try {
    assemble(m);
    FAIL() << "expected a ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), AnyOf(HasSubstr("hinge.n"), HasSubstr("bob.m")));
  }
}

TEST(Assembler, InertiaMustBePhysical) {
  Model m;
  RigidBody::Params p;
  p.mass.I = Vec3d(1.0, 1.0, 3.0).asDiagonal();  // 1 + 1 < 3 violates the triangle inequality
  m.add<RigidBody>("body", p);
  try {
    assemble(m);
    FAIL() << "expected a ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("body.I"), HasSubstr("triangle")));
  }
}

TEST(Assembler, OrderOfAdditionAndConnectionDoesNotChangeTheDae) {
  auto a = test::assemble_named("Pendulum");
  auto b = test::assemble_named("ReversedPendulum");
  EXPECT_EQ(a.dae.variable_names(), b.dae.variable_names());
  EXPECT_EQ(a.dae.equation_names(), b.dae.equation_names());
  EXPECT_EQ(a.dae.row_index(), b.dae.row_index());
}

}  // namespace
}  // namespace flexframe
