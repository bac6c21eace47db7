#include "flexframe/components/rigid_body.hpp"

namespace flexframe {

RootVars declare_root(Declaration& d, const Component& c, const RootStart& s) {
  const double err = (s.T * s.T.transpose() - Mat3d::Identity()).cwiseAbs().maxCoeff();
  require(err < 1e-9 && s.T.determinant() > 0.0, c, "start.T",
          "start orientation must be a rotation matrix; |T·Tᵀ − I| is", err);
  RootVars k;
  k.r = d.variables<3>("r_0", "m", s.r_0, true);
  k.Q = d.variables<4>("Q", "1", T_to_quaternion(s.T), true);
  k.v = d.variables<3>("v_0", "m/s", s.v_0, true);
  k.w = d.variables<3>("w_a", "rad/s", s.w_a, true);
  k.kin = declare_frame_equations(d, "root");
  k.der_r = d.equations("der_r_0", 3, EqKind::kInternal);
  k.der_Q = d.equations("der_Q", 4, EqKind::kInternal);
  return k;
}

RigidBody::RigidBody(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  potential_root(frame_a);
}

namespace {
/// E_kin [J] and E_pot [J] (gravitational), two explicit outputs.
void declare_energy(Declaration& d, Vars<2>& vars, Eqs& eqs) {
  vars.local = d.variable("E_kin", "J", 0.0).local;
  d.variable("E_pot", "J", 0.0);
  eqs = d.equations("energy", 2, EqKind::kInternal);
}
}  // namespace

void RigidBody::declare(Declaration& d) {
  check_mass_properties(*this, p_.mass);
  g_ = d.gravity();
  if (d.root()) root_ = declare_root(d, *this, p_.start);
  f_ = d.equations("newton", 3, EqKind::kFlow);
  t_ = d.equations("euler", 3, EqKind::kFlow);
  declare_energy(d, energy_vars_, energy_);
}

BodyShape::BodyShape(const std::string& name, const Params& p) : ComponentBase(name), p_(p) {
  potential_root(frame_a);
  edge(frame_a, frame_b);
}

void BodyShape::declare(Declaration& d) {
  require_finite(*this, "r_AB", p_.r_AB);
  check_mass_properties(*this, p_.mass);
  g_ = d.gravity();
  if (d.root()) root_ = declare_root(d, *this, p_.start);
  kin_b_ = declare_frame_equations(d, "kin");
  f_ = d.equations("newton", 3, EqKind::kFlow);
  t_ = d.equations("euler", 3, EqKind::kFlow);
  declare_energy(d, energy_vars_, energy_);
}

RigidBody::RigidBody(const std::string& name) : RigidBody(name, Params{}) {}

BodyShape::BodyShape(const std::string& name) : BodyShape(name, Params{}) {}

}  // namespace flexframe
