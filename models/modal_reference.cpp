#include "models/modal_reference.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "flexframe/components/flexible_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = 3.14159265358979323846;

/// Modal damping φᵢᵀ·C·φⱼ (i ≠ j) above this fraction of √(cᵢᵢ·cⱼⱼ) couples the modes: the
/// damping is then not of the form α1·m_ff + α2·K and the modes cannot be solved one by one.
constexpr double kMaxCoupling = 1e-6;

[[noreturn]] void refuse(const std::string& what) {
  throw ModelError("modal reference: " + what);
}

std::string vec_text(const Vec3d& v) {
  // + 0.0: no "-0" for a zero that came out of a negated residual
  return "(" + exact_text(v(0) + 0.0) + ", " + exact_text(v(1) + 0.0) + ", " +
         exact_text(v(2) + 0.0) + ")";
}

bool is_load(const Component& c) {
  const std::string t = c.type();
  return t == "WorldForce" || t == "WorldTorque" || t == "FrameForce" || t == "FrameTorque";
}

bool is_source(const Component& c) {
  const std::string t = c.type();
  return t == "World" || t == "Fixed";
}

/// Evaluates one component's own residual at chosen values of its local variables: the only
/// public view of its parameters and time functions (a load's value, a clamp's pose, a joint's
/// prescribed motion). The component must have been declared (assembled).
class Probe {
 public:
  explicit Probe(const Component& c)
      : c_(c), y_(c.n_local(), 0.0), yp_(c.n_local(), 0.0), r_(c.n_equations(), 0.0), scratch_(c) {}
  const Frame& frame(const std::string& name) const {
    for (const Frame* f : c_.frames())
      if (f->name() == name) return *f;
    refuse(c_.name() + " (" + c_.type() + ") has no frame " + name);
  }
  void set_T(const Frame& f, const Mat3d& T) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) y_[f.local() + FrameLayout::T + 3 * i + j] = T(i, j);
  }
  /// Local index of internal variable `name`.
  int var(const std::string& name) const {
    const auto& v = c_.variables();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i].name == name)
        return static_cast<int>(c_.frames().size()) * FrameLayout::size + int(i);
    refuse(c_.name() + " (" + c_.type() + ") has no variable " + name);
  }
  double& y(int local) { return y_[local]; }
  bool has_block(const std::string& name) const {
    for (const EqBlock& b : c_.equation_blocks())
      if (b.name == name) return true;
    return false;
  }
  void eval(double t) {
    std::fill(r_.begin(), r_.end(), 0.0);
    const Eval<double> x(y_.data(), yp_.data(), t, scratch_.get());
    Residual<double> r(r_.data());
    c_.residual(x, r);
  }
  /// Residual entry `i` of block `name` after eval().
  double res(const std::string& name, int i = 0) const {
    for (const EqBlock& b : c_.equation_blocks())
      if (b.name == name) return r_[b.offset + i];
    refuse(c_.name() + " (" + c_.type() + ") has no equation block " + name);
  }
  Vec3d res3(const std::string& name) const {
    return Vec3d(res(name, 0), res(name, 1), res(name, 2));
  }
  Mat3d res33(const std::string& name) const {
    Mat3d m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = res(name, 3 * i + j);
    return m;
  }

 private:
  const Component& c_;
  std::vector<double> y_, yp_, r_;
  ComponentScratch<double> scratch_;
};

/// A World's or Fixed's frame_b pose: its residual r_0 − r, T − T0 at r_0 = 0, T = 0.
std::pair<Vec3d, Mat3d> source_pose(const Component& c) {
  Probe p(c);
  p.eval(0.0);
  return {Vec3d(Vec3d::Zero() - p.res3("kin.r_0")), Mat3d(Mat3d::Zero() - p.res33("kin.R.T"))};
}

/// A load's force and torque on what its frame_b is connected to, resolved in that frame with
/// orientation T: the residual flow + load at zero flows.
std::pair<Vec3d, Vec3d> load_value(const Component& c, const Mat3d& T, double t) {
  Probe p(c);
  p.set_T(p.frame("frame_b"), T);
  p.eval(t);
  return {p.res3("flow.f"), p.res3("flow.t")};
}

/// s(t), ṡ(t), s̈(t) of a prismatic joint's prescribed motion: residuals s − s(t) etc. at zero.
Vec3d slider_motion(const Component& c, double t) {
  Probe p(c);
  p.eval(t);
  return -Vec3d(p.res("prescribed_s"), p.res("prescribed_v"), p.res("prescribed_a"));
}

enum Kind { kQ, kQd, kU, kTheta, kRb, kRa };

}  // namespace

ModalFree modal_free_response(double omega, double zeta, double t) {
  ModalFree f;
  const double sigma = zeta * omega;
  if (zeta < 1.0) {
    const double wd = omega * std::sqrt((1.0 - zeta) * (1.0 + zeta));  // no cancellation near 1
    const double e = std::exp(-sigma * t);
    f.c = e * std::cos(wd * t);
    f.g = wd > 0.0 ? e * std::sin(wd * t) / wd : e * t;
    f.gd = f.c - sigma * f.g;
  } else if (zeta == 1.0) {
    const double e = std::exp(-sigma * t);
    f.c = e;
    f.g = e * t;
    f.gd = e * (1.0 - sigma * t);
  } else {
    // roots s1 = −σ + β (slow), s2 = −σ − β; s1 = −ω²/(σ + β) avoids the cancellation σ − β of
    // a stiff over-damped mode
    const double beta = omega * std::sqrt((zeta - 1.0) * (zeta + 1.0));
    const double s2 = -(sigma + beta), s1 = -omega * omega / (sigma + beta);
    const double A = std::exp(s1 * t), B = std::exp(s2 * t);
    // e^{s1 t} − e^{s2 t} = e^{s2 t}·(e^{2βt} − 1): expm1 keeps it exact as β·t → 0 (near
    // critical), where the difference of the exponentials would cancel
    const double x = 2.0 * beta * t;
    const double diff = x < 1.0 ? B * std::expm1(x) : A - B;
    f.c = 0.5 * (A + B);
    f.g = diff / (2.0 * beta);
    // g' = (s1·e^{s1 t} − s2·e^{s2 t})/(s1 − s2): both terms of one sign except near a zero of
    // g'; c − σ·g would lose the factor σ/(σ − β) ≈ 4ζ² for a strongly over-damped mode
    f.gd = beta > 0.5 * sigma ? (s1 * A - s2 * B) / (2.0 * beta) : f.c - sigma * f.g;
  }
  return f;
}

Eigen::Vector2d modal_step_response(double omega, double zeta, double t) {
  // x = (1 − h)/ω², h = c + σ·g; x' = −h'/ω² = g
  const ModalFree f = modal_free_response(omega, zeta, t);
  const double h = f.c + zeta * omega * f.g;
  return Eigen::Vector2d((1.0 - h) / (omega * omega), f.g);
}

Eigen::Vector2d modal_sine_response(double omega, double zeta, double Omega, double F_s, double F_c,
                                    double t) {
  // steady state x_p = X_s·sin Ωt + X_c·cos Ωt, then the free responses that start it from rest:
  // x = x_p − x_p(0)·h − x_p'(0)·g
  const double k = omega * omega - Omega * Omega, d = 2.0 * zeta * omega * Omega;
  const double D = k * k + d * d;
  if (!(D > 0.0))
    throw ModelError("modal reference: an undamped mode at " + exact_text(omega) +
                     " rad/s is in resonance with the base motion at " + exact_text(Omega) +
                     " rad/s: its response grows without bound");
  const double X_s = (k * F_s + d * F_c) / D, X_c = (k * F_c - d * F_s) / D;
  const ModalFree f = modal_free_response(omega, zeta, t);
  const double sigma = zeta * omega, h = f.c + sigma * f.g, hd = -omega * omega * f.g;
  const double sn = std::sin(Omega * t), cs = std::cos(Omega * t);
  const double x = X_s * sn + X_c * cs - X_c * h - Omega * X_s * f.g;
  const double xd = Omega * (X_s * cs - X_c * sn) - X_c * hd - Omega * X_s * f.gd;
  return Eigen::Vector2d(x, xd);
}

std::vector<double> output_times(double t_start, double t_end, double dt_out) {
  // as simulate() places them (solver/ida_solver.cpp)
  const long rows = static_cast<long>(std::ceil((t_end - t_start) / dt_out - 1e-9)) + 1;
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(std::max(rows, 1L)));
  t.push_back(t_start);
  for (long k = 1; k < rows; ++k) {
    double tk = t_start + static_cast<double>(k) * dt_out;
    if (tk > t_end - 1e-9 * dt_out) tk = t_end;
    t.push_back(tk);
  }
  return t;
}

ModalReference::ModalReference(const Model& model, const Dae& dae, double t_start) : t0_(t_start) {
  // ---- the one flexible body
  const FlexibleBody* beam = nullptr;
  std::string bodies;
  int n_bodies = 0;
  for (const auto& c : model.components())
    if (const auto* fb = dynamic_cast<const FlexibleBody*>(c.get())) {
      beam = fb;
      bodies += (n_bodies++ ? ", " : "") + c->name();
    }
  if (n_bodies == 0)
    refuse(
        "the model has no flexible body (DynBeam); the reference is the modal "
        "solution of one clamped beam");
  if (n_bodies > 1)
    refuse("the model has " + std::to_string(n_bodies) + " flexible bodies (" + bodies +
           "); the reference is for one clamped beam");
  beam_ = beam->name();
  // every component must belong to the scene: the beam, sources, loads, one prismatic
  for (const auto& c : model.components()) {
    if (c.get() == beam || is_source(*c) || is_load(*c)) continue;
    if (std::string(c->type()) == "Prismatic" && slider_ == nullptr) {
      slider_ = c.get();
      continue;
    }
    refuse(c->name() + " (" + c->type() +
           ") is not part of a clamped-beam scene: one beam, World/Fixed, loads at frame_b and at "
           "most one prescribed Prismatic driving frame_a");
  }

  const FlexibleData& D = beam->data();
  if (beam->segments() != 1)
    refuse(beam_ + ": segments = " + std::to_string(beam->segments()) +
           "; a chain of segments is not one linear beam (use segments = 1)");
  if (D.KG[0].size() != 0)
    refuse(beam_ +
           ": geometric stiffening is on; its K_G depends on the loads, so the beam is "
           "not linear (switch stiffening off)");
  if (beam->is_root())
    refuse(beam_ +
           ": frame_a is free (the beam is a root of its tree); the reference needs it "
           "clamped or driven");
  for (const VarSpec& v : beam->variables())
    if ((v.name.rfind("q[", 0) == 0 || v.name.rfind("qd[", 0) == 0) && v.start != 0.0)
      refuse(beam_ + "." + v.name + " starts at " + exact_text(v.start) +
             "; the reference starts from rest, undeformed");

  // ---- connection sets (nodes) of every frame
  std::map<const Frame*, const Frame*> parent;
  for (const auto& c : model.components())
    for (const Frame* f : c->frames()) parent[f] = f;
  auto root = [&](const Frame* f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  for (const auto& [a, b] : model.connections()) parent[root(a)] = root(b);
  auto members = [&](const Frame& f) {
    std::vector<const Frame*> m;
    const Frame* r = root(&f);
    for (auto& kv : parent)
      if (kv.first != &f && root(kv.first) == r) m.push_back(kv.first);
    return m;
  };
  auto list = [](const std::vector<const Frame*>& m) {
    std::string s;
    for (const Frame* f : m)
      s += (s.empty() ? "" : ", ") + f->path() + " (" + f->owner().type() + ")";
    return s.empty() ? std::string("nothing") : s;
  };

  // ---- frame_b: free, or loads only
  const std::vector<const Frame*> at_b = members(beam->frame_b);
  for (const Frame* f : at_b) {
    if (&f->owner() == beam) refuse(beam_ + ": frame_a and frame_b are connected to each other");
    if (!is_load(f->owner()))
      refuse(beam_ + ".frame_b is connected to " + list(at_b) +
             "; the reference needs frame_b free or loaded only (clamped at frame_a)");
  }

  // ---- frame_a: clamped by a source, or carried by the prismatic from a clamped node
  const std::vector<const Frame*> at_a = members(beam->frame_a);
  const Component* clamp = nullptr;
  const Frame* slider_frame = nullptr;
  for (const Frame* f : at_a) {
    if (is_source(f->owner()))
      clamp = &f->owner();
    else if (&f->owner() == slider_)
      slider_frame = f;
    else if (!is_load(f->owner()))
      refuse(beam_ + ".frame_a is connected to " + list(at_a) +
             "; the reference needs frame_a clamped (World, Fixed) or driven by a Prismatic");
  }
  if (slider_ && !slider_frame)
    refuse(slider_->name() + " (Prismatic) does not carry " + beam_ +
           ".frame_a; the only joint the reference allows drives frame_a");
  if (clamp && slider_frame)
    refuse(beam_ + ".frame_a is held by " + clamp->name() + " and driven by " + slider_->name());
  if (!clamp && !slider_frame)
    refuse(beam_ + ".frame_a is connected to " + list(at_a) +
           "; the reference needs frame_a clamped (World, Fixed) or driven by a Prismatic");
  Vec3d r_a0;
  if (clamp) {
    std::tie(r_a0, T_a_) = source_pose(*clamp);
  } else {
    // the slider's other frame must sit on a clamped node
    Probe probe(*slider_);
    const Frame& fa = probe.frame("frame_a");
    const Frame& fb = probe.frame("frame_b");
    const Frame& ground = slider_frame == &fa ? fb : fa;
    slider_sign_ = slider_frame == &fb ? 1.0 : -1.0;  // r_b = r_a + d·s
    const Component* g = nullptr;
    const std::vector<const Frame*> at_g = members(ground);
    for (const Frame* f : at_g)
      if (is_source(f->owner()))
        g = &f->owner();
      else if (!is_load(f->owner()))
        refuse(ground.path() + " is connected to " + list(at_g) +
               "; the reference needs the prismatic's other frame clamped (World, Fixed)");
    if (!g)
      refuse(ground.path() + " is connected to " + list(at_g) +
             "; the reference needs the prismatic's other frame clamped (World, Fixed)");
    Vec3d r_g;
    std::tie(r_g, T_a_) = source_pose(*g);  // a prismatic keeps the orientation
    if (!probe.has_block("prescribed_s"))
      refuse(slider_->name() +
             ": the axis is free, not prescribed; its motion would depend on "
             "the beam (give it a prescribed motion)");
    // d: kin.a_0 = a_b − a_a − T_aᵀ·n·s̈ at a = 1 and zero accelerations
    probe.set_T(fa, T_a_);
    probe.set_T(fb, T_a_);
    probe.y(probe.var("a")) = 1.0;
    probe.eval(t0_);
    d_ = -slider_sign_ * probe.res3("kin.a_0");
    const Vec3d m0 = slider_motion(*slider_, t0_);
    r_a0 = r_g + d_ * m0(0);
    // fit s(τ) = c + a_s·sin Ωτ + a_c·cos Ωτ, τ = t − t0: s̈ = −Ω²·(s − c) at two times. The
    // second time is the candidate where s has moved most (Ω·τ1 should not be a multiple of 2π);
    // check_inputs() then compares the fit with the joint's own s, ṡ, s̈ on the whole grid.
    double best = 0.0, t1 = 0.0;
    for (double t : {0.1234567, 0.0123457, 0.00123457, 1.23457e-4, 0.0234567, 0.0034567})
      if (std::abs(slider_motion(*slider_, t0_ + t)(0) - m0(0)) > best) {
        best = std::abs(slider_motion(*slider_, t0_ + t)(0) - m0(0));
        t1 = t;
      }
    if (m0(1) == 0.0 && m0(2) == 0.0 && best == 0.0) {
      base_ = false;  // s stays at s(t0): a clamp in effect (check_inputs confirms it)
      s_c_ = m0(0);
    } else {
      const Vec3d m1 = slider_motion(*slider_, t0_ + t1);
      const double Omega2 = best > 0.0 ? -(m1(2) - m0(2)) / (m1(0) - m0(0)) : 0.0;
      if (!(Omega2 > 0.0) || !std::isfinite(Omega2))
        refuse(slider_->name() +
               ": the prescribed motion is not a sine (s̈ ≠ −Ω²·(s − c)); the "
               "reference does steps and sine base motions");
      base_ = true;
      Omega_ = std::sqrt(Omega2);
      a_c_ = -m0(2) / Omega2;
      a_s_ = m0(1) / Omega_;
      s_c_ = m0(0) - a_c_;
    }
  }
  r_a0_ = r_a0;

  // ---- gravity
  Vec3d g = Vec3d::Zero();
  for (const auto& c : model.components())
    if (const Vec3d* gc = c->gravity()) g = *gc;

  // ---- frame_b's loads at t0, resolved in frame_b ≈ frame_a (linear: T_b ≈ T_a)
  for (const Frame* f : at_b) {
    const Component& c = f->owner();
    std::vector<double> bp;
    c.breakpoints(bp);
    for (double t : bp)
      if (t > t0_)
        refuse(c.name() + " (" + c.type() + ") changes at t = " + exact_text(t) +
               " s; the reference needs loads constant from the start (steps at t = " +
               exact_text(t0_) + " s)");
    loads_.push_back(&c);
    const auto [f_b, t_b] = load_value(c, T_a_, t0_);
    f_b_ += f_b;
    t_b_ += t_b;
  }

  // ---- the linear system m_ff·q̈ + C·q̇ + K·q = Q_b − S̄ᵀ·α
  const FlexibleInvariants& I = D.inv;
  n_ = I.n;
  u_b_ = D.u_b;
  theta_b_ = D.theta_b;
  p0_b_ = D.p0_b;
  const Eigen::MatrixXd K(I.K), M(I.mff);
  const Eigen::MatrixXd C = D.C.size() != 0 ? Eigen::MatrixXd(D.C) : Eigen::MatrixXd::Zero(n_, n_);
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(n_);
  for (int k = 0; k < 3; ++k) {
    Q(u_b_[k]) += f_b_(k);
    Q(theta_b_[k]) += t_b_(k);
  }
  Q += I.Sbar.transpose() * (T_a_ * g);  // −S̄ᵀ·α with α = T_a·(0 − g)
  const Eigen::VectorXd Q_base = -I.Sbar.transpose() * (T_a_ * d_);  // per unit s̈

  // the solver factors m_ff by Cholesky without reporting a failure: check it first
  if (Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success)
    refuse(beam_ + ": m_ff is not positive definite (a massless body?); the reference needs " +
           "every deformation dof to carry mass");
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
      K, M, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (es.info() != Eigen::Success) refuse(beam_ + ": the eigensolver K·φ = ω²·m_ff·φ failed");
  const Eigen::VectorXd w2 = es.eigenvalues();
  if (!(w2(0) > 0.0))
    refuse(beam_ + ": K is singular (smallest ω² = " + exact_text(w2(0)) +
           "); the reference needs a clamped beam");
  phi_ = es.eigenvectors();
  omega_ = w2.cwiseSqrt();
  const Eigen::MatrixXd Cm = phi_.transpose() * C * phi_;
  zeta_.resize(n_);
  for (int i = 0; i < n_; ++i) zeta_(i) = Cm(i, i) / (2.0 * omega_(i));
  // rounding of φᵀ·C·φ: about n·ε of the largest modal damping, whatever the pair
  const double floor = 8.0 * n_ * kEps * Cm.diagonal().cwiseAbs().maxCoeff();
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < i; ++j) {
      const double ref = std::sqrt(std::abs(Cm(i, i) * Cm(j, j))) + floor;
      const double c = ref > 0.0 ? std::abs(Cm(i, j)) / ref : 0.0;
      coupling_ = std::max(coupling_, c);
    }
  if (coupling_ > kMaxCoupling)
    refuse(beam_ + ": the damping couples the modes (|φᵢᵀ·C·φⱼ| up to " + exact_text(coupling_) +
           " of √(cᵢᵢ·cⱼⱼ)); the reference needs C = α1·m_ff + α2·K");
  if (zeta_.minCoeff() < 0.0) refuse(beam_ + ": negative modal damping");
  q_step_ = Q;
  p_step_ = phi_.transpose() * Q;
  p_base_ = phi_.transpose() * Q_base;

  // ---- columns: those of `run` that the reference computes, in its order
  std::map<std::string, Column> can;
  const std::string pre = beam_ + ".";
  for (int i = 0; i < n_; ++i) {
    can[pre + "q[" + std::to_string(i + 1) + "]"] = {kQ, i};
    can[pre + "qd[" + std::to_string(i + 1) + "]"] = {kQd, i};
  }
  for (int k = 0; k < 3; ++k) {
    const std::string s = "[" + std::to_string(k + 1) + "]";
    can[pre + "u_b" + s] = {kU, k};
    can[pre + "theta_b" + s] = {kTheta, k};
    can[pre + "frame_b.r_0" + s] = {kRb, k};
    can[pre + "frame_a.r_0" + s] = {kRa, k};
  }
  for (const std::string& name : dae.output_names()) {
    const auto it = can.find(name);
    if (it == can.end()) continue;
    names_.push_back(name);
    columns_.push_back(it->second);
  }
  if (names_.empty()) refuse(beam_ + ": none of its outputs is among the model's");

  std::ostringstream s;
  int over = 0;
  for (int i = 0; i < n_; ++i) over += zeta_(i) > 1.0;
  s << beam_ << ": " << n_ << " modes, f = " << omega_(0) / (2 * kPi) << " .. "
    << omega_(n_ - 1) / (2 * kPi) << " Hz, zeta = " << zeta_(0) << " .. " << zeta_(n_ - 1) << " ("
    << over << " over-damped), damping coupling " << coupling_ << "\n";
  if (clamp)
    s << "  frame_a clamped by " << clamp->name() << " at " << vec_text(r_a0_) << " m\n";
  else
    s << "  frame_a driven by " << slider_->name() << " along " << vec_text(d_)
      << (base_ ? ", s = " + exact_text(s_c_ + 0.0) + " + " + exact_text(a_s_) + "·sin(" +
                      exact_text(Omega_) + "·t) + " + exact_text(a_c_ + 0.0) + "·cos(" +
                      exact_text(Omega_) + "·t) m"
                : std::string(", at rest"))
      << "\n";
  s << "  frame_b load " << vec_text(f_b_) << " N, " << vec_text(t_b_)
    << " N·m (in frame_a); gravity " << vec_text(g) << " m/s2";
  summary_ = s.str();
}

void ModalReference::check_inputs(const std::vector<double>& times) const {
  std::vector<double> ts;
  for (std::size_t k = 0; k < times.size(); ++k) {
    ts.push_back(times[k]);
    if (k + 1 < times.size()) ts.push_back(0.5 * (times[k] + times[k + 1]));  // between rows too
  }
  for (const Component* c : loads_) {
    const auto v0 = load_value(*c, T_a_, t0_);
    for (double t : ts)
      if (load_value(*c, T_a_, t) != v0)
        refuse(c->name() + " (" + c->type() + ") at t = " + exact_text(t) +
               " s differs from its value at t = " + exact_text(t0_) +
               " s; the reference needs loads constant from the start (steps)");
  }
  if (!slider_) return;
  const double amp = std::abs(a_s_) + std::abs(a_c_) + std::abs(s_c_);
  for (double t : ts) {
    const Vec3d m = slider_motion(*slider_, t);
    const double tau = t - t0_, sn = std::sin(Omega_ * tau), cs = std::cos(Omega_ * tau);
    const Vec3d fit(s_c_ + a_s_ * sn + a_c_ * cs, Omega_ * (a_s_ * cs - a_c_ * sn),
                    -Omega_ * Omega_ * (a_s_ * sn + a_c_ * cs));
    // the fitted sine against the joint's own function; Ω from a difference carries a few ε
    const Vec3d scale(amp, Omega_ * amp, Omega_ * Omega_ * amp);
    for (int i = 0; i < 3; ++i)
      if (std::abs(m(i) - fit(i)) > 1e-9 * scale(i))
        refuse(slider_->name() + ": the prescribed motion at t = " + exact_text(t) +
               " s is not the sine s = c + a·sin(Ωt) + b·cos(Ωt) fitted at the start; the "
               "reference does sine base motions from rest only");
  }
}

void ModalReference::evaluate(double t, double* out) const {
  const double tau = t - t0_;
  Eigen::VectorXd x(n_), xd(n_);
  const double Fs = -Omega_ * Omega_ * a_s_, Fc = -Omega_ * Omega_ * a_c_;  // s̈ = Fs·sin + Fc·cos
  for (int i = 0; i < n_; ++i) {
    Eigen::Vector2d r = p_step_(i) * modal_step_response(omega_(i), zeta_(i), tau);
    if (base_ && p_base_(i) != 0.0)
      r += modal_sine_response(omega_(i), zeta_(i), Omega_, Fs * p_base_(i), Fc * p_base_(i), tau);
    x(i) = r(0);
    xd(i) = r(1);
  }
  const Eigen::VectorXd q = phi_ * x, qd = phi_ * xd;
  const double s =
      base_ ? s_c_ + a_s_ * std::sin(Omega_ * tau) + a_c_ * std::cos(Omega_ * tau) : s_c_;
  const Vec3d r_a = r_a0_ + d_ * (s - (s_c_ + a_c_));  // r_a0 is at s(t0) = c + a_c
  Vec3d u;
  for (int k = 0; k < 3; ++k) u(k) = q(u_b_[k]);
  const Vec3d r_b = r_a + T_a_.transpose() * (p0_b_ + u);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    const int i = columns_[c].index;
    switch (columns_[c].kind) {
      case kQ:
        out[c] = q(i);
        break;
      case kQd:
        out[c] = qd(i);
        break;
      case kU:
        out[c] = q(u_b_[i]);
        break;
      case kTheta:
        out[c] = q(theta_b_[i]);
        break;
      case kRb:
        out[c] = r_b(i);
        break;
      case kRa:
        out[c] = r_a(i);
        break;
    }
  }
}

std::string ModalReference::describe() const {
  return summary_;
}

std::vector<double> ReferenceTable::column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::out_of_range("no reference column " + name);
  const std::size_t c = static_cast<std::size_t>(it - names.begin());
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[c]);
  return v;
}

ReferenceTable modal_reference(const Model& model, const Dae& dae,
                               const std::vector<double>& times) {
  const ModalReference ref(model, dae, times.empty() ? 0.0 : times.front());
  ref.check_inputs(times);
  ReferenceTable tab;
  tab.names = ref.names();
  tab.t = times;
  tab.rows.assign(times.size(), std::vector<double>(tab.names.size()));
  for (std::size_t k = 0; k < times.size(); ++k) ref.evaluate(times[k], tab.rows[k].data());
  return tab;
}

}  // namespace flexframe
