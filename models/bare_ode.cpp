#include "models/bare_ode.hpp"

#include "flexframe/components/flexible_body.hpp"
#include "flexframe/core/errors.hpp"
#include "models/modal_reference.hpp"

namespace flexframe {

BareLinearOde::BareLinearOde(const std::string& name, Params p)
    : ComponentBase(name), p_(std::move(p)) {}

void BareLinearOde::declare(Declaration& d) {
  const int n = static_cast<int>(p_.F.size());
  if (p_.M.rows() != n || p_.K.rows() != n || (p_.C.size() != 0 && p_.C.rows() != n))
    throw ParameterError(name() + ": M, C, K and F must have the same size " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("q[" + std::to_string(i + 1) + "]", "m|rad", 0.0, true);
    if (i == 0) q_ = v;
  }
  for (int i = 0; i < n; ++i) {
    const Var v = d.variable("qd[" + std::to_string(i + 1) + "]", "m/s|rad/s", 0.0, true);
    if (i == 0) qd_ = v;
  }
  der_q_ = d.equations("der_q", n, EqKind::kInternal);
  motion_ = d.equations("motion", n, EqKind::kInternal);
}

ScratchSize BareLinearOde::scratch_size() const {
  return {4 * static_cast<std::size_t>(p_.F.size()), 0};
}

template <class S>
void BareLinearOde::equations(const Eval<S>& x, Residual<S>& r) const {
  const int n = static_cast<int>(p_.F.size());
  S* q = x.scratch(4 * static_cast<std::size_t>(n));  // the Workspace's
  S* qd = q + n;
  S* qdd = qd + n;
  S* res = qdd + n;
  for (int i = 0; i < n; ++i) {
    q[i] = x(Var{q_.local + i});
    qd[i] = x(Var{qd_.local + i});
    qdd[i] = x.der(Var{qd_.local + i});
    res[i] = S(-p_.F(i));
  }
  multiply_add(p_.M, qdd, res);
  if (p_.C.size() != 0) multiply_add(p_.C, qd, res);
  multiply_add(p_.K, q, res);
  for (int i = 0; i < n; ++i) {
    r(der_q_, i) = x.der(Var{q_.local + i}) - qd[i];
    r(motion_, i) = res[i];
  }
}

template void BareLinearOde::equations(const Eval<double>&, Residual<double>&) const;
template void BareLinearOde::equations(const Eval<Dual>&, Residual<Dual>&) const;
template void BareLinearOde::equations(const Eval<Dep>&, Residual<Dep>&) const;

std::unique_ptr<Model> bare_linear_ode(const Model& model, const Dae& dae) {
  const ModalReference ref(model, dae);
  if (ref.base_motion())
    throw ModelError(ref.beam() +
                     ": frame_a is driven by a prescribed motion; the bare linear ODE takes step "
                     "loads and gravity only");
  const auto* beam = dynamic_cast<const FlexibleBody*>(model.find(ref.beam()));
  const FlexibleData& D = beam->data();
  auto bare = std::make_unique<Model>();
  bare->add<BareLinearOde>(ref.beam(),
                           BareLinearOde::Params{D.inv.mff, D.C, D.inv.K, ref.step_load()});
  return bare;
}

}  // namespace flexframe
