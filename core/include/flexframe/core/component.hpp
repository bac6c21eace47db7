// flexframe/core/component.hpp — Frame connectors, the component base class and the views a
// component's residual code reads from and writes to.
//
// A component declares Frames (in its constructor), internal variables and equation blocks (in
// declare(), once the assembler has decided whether it is a root), and states residuals in a
// template `equations(const Eval<S>&, Residual<S>&)`. It never assigns a variable, so it has no
// preferred direction: the same residual serves whichever side of it the tree is rooted on.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexframe/core/jet.hpp"
#include "flexframe/core/math.hpp"

namespace flexframe {

class Component;

/// Layout of a Frame's 30 variables in its owner's local vector.
/// Potentials (shared by every frame of a connection set): r_0 [m] world position, T the 3x3
/// transform world -> frame (Modelica's R.T, row-major), v_0 [m/s] and a_0 [m/s²] world velocity
/// and acceleration, w [rad/s] and z [rad/s²] angular velocity and acceleration resolved in the
/// frame. Flows (one set per frame, summing to zero over a connection set): cut force f [N] and cut
/// torque t [N·m], resolved in the frame, acting on the component.
struct FrameLayout {
  static constexpr int r_0 = 0, T = 3, v_0 = 12, w = 15, a_0 = 18, z = 21;
  static constexpr int f = 24, t = 27;
  static constexpr int potentials = 24, flows = 6, size = 30;
};

/// A Frame connector of a component.
class Frame {
 public:
  /// Registers the frame with its owner; declare frames as members, in order.
  /// An optional frame may stay unconnected (its flows are then zero); others must be connected.
  Frame(Component* owner, std::string name, bool optional = false);
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;

  Component& owner() const { return *owner_; }
  const std::string& name() const { return name_; }
  /// "component.frame"
  std::string path() const;
  bool optional() const { return optional_; }
  /// First index of this frame's variables in the owner's local vector.
  int local() const { return index_ * FrameLayout::size; }

 private:
  Component* owner_;
  std::string name_;
  int index_;
  bool optional_;
};

/// Handle to N consecutive internal variables of a component.
template <int N>
struct Vars {
  int local = -1;
};
using Var = Vars<1>;

/// Handle to a block of consecutive equations of a component.
struct Eqs {
  int offset = -1;
  int count = 0;
};

enum class EqKind {
  kKinematic,  ///< pose, velocity or acceleration relation of frames (tree edge, source, root)
  kFlow,       ///< balance of cut forces and torques, Newton–Euler
  kInternal    ///< internal dynamics: coordinate derivatives, force laws, prescribed motion
};

struct VarSpec {
  std::string name;  ///< relative to the component, Modelica-style: "phi", "r_0[2]"
  std::string unit;
  double start = 0.0;
  bool differential = false;  ///< its time derivative appears in the equations
  /// It stands for this time derivative (1 or 2) of `name`, and is named der(…) or der(der(…))
  /// of its full name: the rates of a frame's cut flows (Declaration::flow_rates).
  int der_order = 0;
};

/// The full name of an internal variable of component `component`: "beam.q[1]", or for a rate
/// (VarSpec::der_order) "der(load.frame_b.f[1])", "der(der(load.frame_b.f[1]))".
std::string variable_name(const std::string& component, const VarSpec& v);

/// The kinematic level an equation states, when it states one: the assembler's loop closing
/// (core/loop_closure.cpp) solves the position-level equations alone for the poses.
enum class EqLevel {
  kNone = -1,     ///< not a kinematic relation at one level (a balance, a force law, der(s) = v)
  kPosition = 0,  ///< reads poses and coordinates only: r_b = …, T_b = …, s = s(t)
  kVelocity = 1,
  kAcceleration = 2
};

struct EqBlock {
  std::string name;
  int offset = 0;
  int count = 0;
  EqKind kind = EqKind::kInternal;
  EqLevel level = EqLevel::kNone;
};

/// Which edge of a closed loop the assembler prefers to cut (Component::cut_preference): the
/// cut edge's kinematic relation becomes the loop's constraints.
enum class CutPreference {
  kJoint = 0,  ///< a joint (Revolute, Prismatic): cut first
  kRigid = 1,  ///< a rigid connection (FixedTranslation, BodyShape)
  kBody = 2    ///< a flexible body: cut only when the loop has nothing else
};

/// A kinematic relation a component declares, for the assembler's spanning forest.
struct Link {
  enum class Kind {
    kEdge,          ///< the pose of `b` follows from the pose of `a` and internal coordinates
    kSource,        ///< the pose of `a` is prescribed (World, Fixed)
    kPotentialRoot  ///< the component can own six rigid-body states for the pose of `a`
  };
  Kind kind;
  const Frame* a;
  const Frame* b;  ///< only for edges
};

/// Collects a component's internal variables and equations during declare().
class Declaration {
 public:
  Declaration(Component& c, const Vec3d& gravity, bool root,
              const std::vector<bool>& rate_frames = {})
      : c_(c), gravity_(gravity), root_(root), rate_frames_(rate_frames) {}
  /// A scalar variable.
  Var variable(const std::string& name, const std::string& unit, double start,
               bool differential = false);
  /// N variables named name[1..N].
  template <int N>
  Vars<N> variables(const std::string& name, const std::string& unit,
                    const Eigen::Matrix<double, N, 1>& start, bool differential = false) {
    Vars<N> v;
    for (int i = 0; i < N; ++i) {
      const int l =
          add_variable(name + "[" + std::to_string(i + 1) + "]", unit, start(i), differential);
      if (i == 0) v.local = l;
    }
    return v;
  }
  /// A block of `count` equations, at kinematic level `level` if it states one.
  Eqs equations(const std::string& name, int count, EqKind kind, EqLevel level = EqLevel::kNone);
  /// Whether the assembler asks for the rates of frame f's cut flows: f's node joins a massless
  /// body (Component::massless) to loads only, whose flows the body's rates depend on. A
  /// component asked must declare them (flow_rates) and state them.
  bool wants_flow_rates(const Frame& f) const;
  /// Declares the first and second time derivatives of frame f's cut force and torque, as
  /// resolved in f: 12 variables der(f)[1..3], der(t)[1..3], der(der(f))[1..3], der(der(t))[1..3]
  /// named after the frame; returns the first. Those of a frame the assembler asked for are
  /// summed over f's node like the flows themselves (Σ der(f) = 0, Σ der(der(f)) = 0); another
  /// frame's are the component's own unknowns.
  int flow_rates(const Frame& f);
  /// The World's gravity vector resolved in world [m/s²] (zero when the model has no World).
  const Vec3d& gravity() const { return gravity_; }
  /// Whether the assembler made this component a root (it owns six rigid-body states).
  bool root() const { return root_; }

 private:
  int add_variable(const std::string& name, const std::string& unit, double start,
                   bool differential);
  Component& c_;
  Vec3d gravity_;
  bool root_;
  std::vector<bool> rate_frames_;  // per frame of c_: whether the assembler asks for its rates
};

/// How much scratch space one evaluation of a component needs, in elements: `scalars` of the
/// evaluation's scalar type S (double, Dual or Dep) and `doubles` of double besides (for
/// dense_jacobian's own products).
struct ScratchSize {
  std::size_t scalars = 0, doubles = 0;
  /// Each count the larger of the two.
  ScratchSize max(const ScratchSize& o) const {
    return {std::max(scalars, o.scalars), std::max(doubles, o.doubles)};
  }
};

/// The scratch space an evaluation may write: a Dae::Workspace's (or a ComponentScratch's), never
/// the component's own, so that one component can be evaluated by several threads at once.
template <class S>
struct Scratch {
  S* scalars = nullptr;
  std::size_t n_scalars = 0;
  double* doubles = nullptr;
  std::size_t n_doubles = 0;
};

/// Read-only view of a component's local variables and their derivatives, at time t, with the
/// scratch space the evaluation may write.
template <class S>
class Eval {
 public:
  Eval(const S* y, const S* yp, double t, Scratch<S> scratch = {})
      : y_(y), yp_(yp), t_(t), scratch_(scratch) {}
  double time() const { return t_; }
  /// The first n scalars of the scratch space (at most Component::scratch_size().scalars), of
  /// unspecified values.
  /// @throws std::logic_error when the caller gave less (a missing Workspace or ComponentScratch).
  S* scratch(std::size_t n) const {
    if (n > scratch_.n_scalars) throw std::logic_error("Eval: scratch space too small");
    return scratch_.scalars;
  }
  /// The first n doubles of the scratch space besides the scalars (at most
  /// Component::scratch_size().doubles), of unspecified values.
  /// @throws std::logic_error when the caller gave less.
  double* scratch_doubles(std::size_t n) const {
    if (n > scratch_.n_doubles) throw std::logic_error("Eval: double scratch space too small");
    return scratch_.doubles;
  }

  S operator()(Var v) const { return y_[v.local]; }
  S der(Var v) const { return yp_[v.local]; }
  template <int N>
  Eigen::Matrix<S, N, 1> operator()(Vars<N> v) const {
    return Eigen::Map<const Eigen::Matrix<S, N, 1>>(y_ + v.local);
  }
  template <int N>
  Eigen::Matrix<S, N, 1> der(Vars<N> v) const {
    return Eigen::Map<const Eigen::Matrix<S, N, 1>>(yp_ + v.local);
  }

  Vec3<S> r_0(const Frame& f) const { return vec(f, FrameLayout::r_0); }
  Mat3<S> T(const Frame& f) const {
    return Eigen::Map<const Eigen::Matrix<S, 3, 3, Eigen::RowMajor>>(y_ + f.local() +
                                                                     FrameLayout::T);
  }
  Vec3<S> v_0(const Frame& f) const { return vec(f, FrameLayout::v_0); }
  Vec3<S> w(const Frame& f) const { return vec(f, FrameLayout::w); }
  Vec3<S> a_0(const Frame& f) const { return vec(f, FrameLayout::a_0); }
  Vec3<S> z(const Frame& f) const { return vec(f, FrameLayout::z); }
  Vec3<S> f(const Frame& fr) const { return vec(fr, FrameLayout::f); }
  Vec3<S> t(const Frame& fr) const { return vec(fr, FrameLayout::t); }

 private:
  Vec3<S> vec(const Frame& f, int field) const {
    return Eigen::Map<const Vec3<S>>(y_ + f.local() + field);
  }
  const S* y_;
  const S* yp_;
  double t_;
  Scratch<S> scratch_;
};

/// Write-only view of a component's residuals.
template <class S>
class Residual {
 public:
  explicit Residual(S* r) : r_(r) {}
  S& operator()(Eqs e, int i = 0) { return r_[e.offset + i]; }
  void set(Eqs e, const S& v) { r_[e.offset] = v; }
  template <int N>
  void set(Eqs e, const Eigen::Matrix<S, N, 1>& v) {
    for (int i = 0; i < N; ++i) r_[e.offset + i] = v(i);
  }
  /// A 3x3 matrix, row-major, as nine equations.
  void set(Eqs e, const Mat3<S>& m) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r_[e.offset + 3 * i + j] = m(i, j);
  }

 private:
  S* r_;
};

/// Base of every component. Derive through ComponentBase<Derived>.
class Component {
 public:
  explicit Component(std::string name);
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  /// The component's type, e.g. "Revolute".
  virtual const char* type() const = 0;

  const std::vector<const Frame*>& frames() const { return frames_; }
  const std::vector<Link>& links() const { return links_; }
  /// Whether this component owns rigid-body states (decided by the assembler).
  bool is_root() const { return root_; }
  /// The gravity vector [m/s², world] if this component defines it (World); else nullptr.
  virtual const Vec3d* gravity() const { return nullptr; }
  /// Whether the user gave this potential root a start state (it is then preferred as root).
  virtual bool has_root_start() const { return false; }
  /// Whether the residual does not depend on time (it never reads Eval::time()): an equation of
  /// such a component that uses one unknown and no derivative fixes that unknown for the whole
  /// run, so the assembler's reduction solves it once and removes both (World, Fixed).
  virtual bool time_invariant() const { return false; }
  /// Appends the times at which an input of this component jumps (see TimeFunction::breakpoints).
  virtual void breakpoints(std::vector<double>& /*out*/) const {}
  /// Appends a warning for each way in which a solution leaves the range where this component's
  /// model is valid (a linear beam bent too far); `x` holds the component's local variables (its
  /// der() and time() are zero: a solution check reads y only) and the scratch space. Each
  /// warning starts with the component's name. Called by the front end on solutions (output
  /// rows, a static equilibrium), never while solving.
  virtual void check_solution(const Eval<double>& /*x*/,
                              std::vector<std::string>& /*warnings*/) const {}
  /// Outputs computed from a solution only where results are written: not unknowns of the DAE,
  /// so they cost nothing while solving (a beam's node positions, for `flexframe view`). Names
  /// relative to the component, Modelica-style ("node[2].r_0[1]"); fixed once declare() ran.
  virtual std::vector<std::string> derived_output_names() const { return {}; }
  /// Their values at the solution x, as for check_solution (y' and time are zero), into out
  /// (one per name).
  virtual void derived_outputs(const Eval<double>& /*x*/, double* /*out*/) const {}
  /// The scratch space one evaluation (residual, dense_jacobian, check_solution) needs; the Eval
  /// it is given carries at least this much. Evaluation state lives there, never in mutable
  /// members, so that a const component (and a const Dae) can be evaluated by several threads.
  /// Valid after prepare().
  virtual ScratchSize scratch_size() const { return {}; }
  /// Lines for `flexframe structure` about how the component models itself (a modal beam's
  /// modes), none by default.
  virtual void describe(std::vector<std::string>& /*lines*/) const {}
  /// How readily the assembler cuts this component's kinematic edge to open a closed loop.
  virtual CutPreference cut_preference() const { return CutPreference::kRigid; }
  /// Whether the component has no inertia at all (a StiffBeam): a frame of it whose node holds
  /// only loads cannot get its acceleration from a mass there, so the assembler asks the
  /// component and the loads for the rates of their cut flows (Declaration::wants_flow_rates),
  /// the differentiated equations an index reduction would need.
  virtual bool massless() const { return false; }
  /// Whether the component is a load that can state the rates of its frame's cut flows when
  /// asked (its flows are functions of time and of its frame's potentials).
  virtual bool states_flow_rates() const { return false; }
  /// The first of frame f's 12 summed flow rates (Declaration::flow_rates), or −1.
  int flow_rate_local(const Frame& f) const;

  const std::vector<VarSpec>& variables() const { return vars_; }
  const std::vector<EqBlock>& equation_blocks() const { return eqs_; }
  /// Number of local variables: 30 per frame, then the internal variables.
  int n_local() const {
    return static_cast<int>(frames_.size()) * FrameLayout::size + n_internal();
  }
  int n_internal() const { return static_cast<int>(vars_.size()); }
  int n_equations() const { return n_equations_; }
  /// Name of local variable `i` relative to the component ("frame_a.r_0[1]", "phi").
  std::string local_name(int i) const;
  /// Full name of local variable `i`: "beam.frame_a.r_0[1]", "beam.q[1]",
  /// "der(force.frame_b.f[1])" (variable_name).
  std::string full_name(int i) const;
  /// Name of local equation `i` relative to the component ("pose.r_0[1]").
  std::string equation_name(int i) const;

  virtual void residual(const Eval<double>& x, Residual<double>& r) const = 0;
  virtual void residual(const Eval<Dual>& x, Residual<Dual>& r) const = 0;
  virtual void residual(const Eval<Dep>& x, Residual<Dep>& r) const = 0;

  /// Local equations whose Jacobian rows dense_jacobian() gives instead of the AD colouring (the
  /// AD pass, residual() with Dual, need not compute them: their values there are not read). A row
  /// that uses nearly every variable (a beam's balance reads all its deformations) shares a column
  /// with every other row, so the colouring would need one AD direction per column it touches and
  /// the Jacobian would cost O(N²); excluded, the other rows colour in a few directions. Valid
  /// after prepare().
  virtual const std::vector<int>& dense_equations() const;
  /// The rows dense_equations() of ∂F/∂y (into dy) and ∂F/∂y' (into dyp), exact, row-major: row k
  /// at k·n_local(), zeroed by the caller. Only entries in the row's structural pattern (what
  /// the Dep evaluation records) may be nonzero.
  virtual void dense_jacobian(const Eval<double>& /*x*/, double* /*dy*/, double* /*dyp*/) const {}

  /// Clears and re-runs declare() for the given role; `rate_frames` (per frame, or empty) says
  /// for which frames the assembler asks for flow rates. Called by the assembler.
  void prepare(bool root, const Vec3d& gravity, const std::vector<bool>& rate_frames = {});

 protected:
  /// Declare internal variables and equation blocks; check parameters (throw ParameterError).
  virtual void declare(Declaration& d) = 0;
  void edge(const Frame& a, const Frame& b) { links_.push_back({Link::Kind::kEdge, &a, &b}); }
  void source(const Frame& a) { links_.push_back({Link::Kind::kSource, &a, nullptr}); }
  void potential_root(const Frame& a) {
    links_.push_back({Link::Kind::kPotentialRoot, &a, nullptr});
  }

 private:
  friend class Frame;
  friend class Declaration;
  std::string name_;
  std::vector<const Frame*> frames_;
  std::vector<Link> links_;
  std::vector<VarSpec> vars_;
  std::vector<EqBlock> eqs_;
  int n_equations_ = 0;
  bool root_ = false;
  std::vector<int> flow_rate_local_;             // per frame: first summed flow rate, or −1
  std::string frame_variable_name(int i) const;  // "frame_a.r_0[1]" for i < 30·frames
};

/// Dispatches the three scalar types to Derived::equations<S>.
template <class Derived>
class ComponentBase : public Component {
 public:
  using Component::Component;
  void residual(const Eval<double>& x, Residual<double>& r) const final { self().equations(x, r); }
  void residual(const Eval<Dual>& x, Residual<Dual>& r) const final { self().equations(x, r); }
  void residual(const Eval<Dep>& x, Residual<Dep>& r) const final { self().equations(x, r); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Scratch space owned by the caller, for evaluating one component outside a Dae (the assembler's
/// pattern stage, tests, probes): sized by the component's scratch_size() when it is made.
template <class S>
class ComponentScratch {
 public:
  explicit ComponentScratch(const Component& c)
      : scalars_(c.scratch_size().scalars), doubles_(c.scratch_size().doubles) {}
  Scratch<S> get() { return {scalars_.data(), scalars_.size(), doubles_.data(), doubles_.size()}; }

 private:
  std::vector<S> scalars_;
  std::vector<double> doubles_;
};

/// Throws ParameterError "<component>.<param>: <what> (<value>)" unless ok.
void require(bool ok, const Component& c, const std::string& param, const std::string& what,
             double value);

/// Throws ParameterError "<component>.<param>[i,j]: must be finite (nan)" for the first entry of
/// a vector or matrix parameter that is NaN or infinite.
template <class Derived>
void require_finite(const Component& c, const std::string& param,
                    const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j)))
        require(false, c,
                param + "[" + std::to_string(i + 1) +
                    (m.cols() > 1 ? "," + std::to_string(j + 1) : std::string()) + "]",
                "must be finite", m(i, j));
}

}  // namespace flexframe
