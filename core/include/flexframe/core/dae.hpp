// flexframe/core/dae.hpp — the assembled, immutable DAE F(t, y, y') = 0 and its exact sparse
// Jacobian.
//
// Produced by assemble() (flexframe/core/assembler.hpp). Evaluations take a mutable Workspace, made
// once by make_workspace(), so that the residual and Jacobian paths never allocate.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flexframe/core/component.hpp"

namespace flexframe {

class Model;

/// What the structure analysis found; printed by `flexframe structure`.
struct StructureReport {
  std::string model_name;
  int n_components = 0, n_nodes = 0, n_connections = 0;
  int n_unknowns = 0, n_equations = 0;
  int n_kinematic = 0, n_flow = 0, n_internal = 0, n_connection = 0;  ///< equations by kind
  std::vector<std::string> states;                                    ///< differential variables
  std::vector<std::string> roots;  ///< components that own rigid-body states
  std::vector<std::string> trees;  ///< one line per kinematic tree: its source and members
  std::vector<std::string>
      loops;            ///< loop cuts: the cut, its constraints, the dependent coordinates
  std::string gravity;  ///< "(0, -9.81, 0) m/s² from world", or why there is none
  std::vector<std::string> notes;  ///< Component::describe of every component
  int index = 1;                   ///< structural differentiation index
  std::vector<int> block_sizes;    ///< BLT blocks in solve order
  /// Cost of one Jacobian: component evaluations with kChunk AD directions each (Σ over the
  /// components of ⌈colours / kChunk⌉), and the rows given by Component::dense_jacobian.
  int jacobian_passes = 0, dense_rows = 0;
  /// The reduction (Assembler's reduce stage): what the solvers integrate, and what it removed.
  struct Reduction {
    bool enabled = true;
    int unknowns = 0, equations = 0;  ///< left for the solvers
    int constants = 0;  ///< unknowns fixed for the whole run (a source's potentials, open flows)
    int aliases = 0;    ///< flows of two-frame nodes, f_b = −f_a
    /// unknowns a size-1 BLT block gives explicitly (a load's cut flows, a node's last flow,
    /// a power), computed by assignment before every evaluation
    int assignments = 0;
  } reduction;
  std::string to_text() const;
};

class Dae {
 public:
  /// Scratch space for one evaluating thread; sized for the largest component. It holds all the
  /// state of an evaluation, the components' own scratch included (Component::scratch_size), so
  /// several threads, each with its own Workspace, can evaluate one const Dae at once.
  struct Workspace {
    std::vector<double> y, yp, r;
    std::vector<Dual> dy, dyp, dr;
    std::vector<double> dense_dy, dense_dyp;  ///< Component::dense_jacobian's rows
    std::vector<double> scratch;              ///< components' scalars, double evaluations
    std::vector<Dual> scratch_dual;           ///< components' scalars, Dual evaluations
    std::vector<double> scratch_doubles;      ///< components' doubles besides the scalars
    std::vector<double> assigned;             ///< the values of the assigned unknowns (reduction)
    std::vector<double> ext;    ///< the Jacobian before the assigned unknowns are eliminated
    std::vector<double> dv;     ///< their derivatives d(assigned)/d(solver's y)
    std::vector<double> zeros;  ///< a y' of zeros, size(): static states
    std::vector<double> y_ahead, assigned_ahead;  ///< expand()'s y' of the assigned unknowns
  };

  /// Unknowns the solvers work on: the model's, less those the assembler's reduction removed
  /// (StructureReport::reduction). residual(), jacobian(), the pattern, start(),
  /// variable_names(), differential(), derivative_level(), leaf() and equation_names() count in
  /// this numbering. It can be 0: a model of a World alone has nothing to solve.
  int size() const { return n_; }
  /// Every named unknown of the model, before the reduction. OutputFn's vectors,
  /// StaticResult::y, check_solution(), find() and output_variables() count in this numbering;
  /// expand() and restrict() convert.
  int full_size() const { return static_cast<int>(subst_.size()); }
  const std::vector<std::string>& full_variable_names() const { return full_names_; }
  /// The full y and y' (full_size() each) at time t of the solver's y and y' (size() each): a
  /// removed constant takes its value (and y' = 0), an alias ±its representative, an assigned
  /// unknown the value its equation gives. An assigned unknown's y' is its rate along the
  /// motion with the solver's y' held, by a forward difference: for one at derivative level (it
  /// reads some y') the y'' term is missing, as for the algebraic y' IDA interpolates. yp null
  /// means y' = 0 (a static state); yp_full may be null.
  void expand(double t, const double* y, const double* yp, double* y_full, double* yp_full,
              Workspace& ws) const;
  /// The solver's y (size()) from a full one: the unknowns the reduction kept.
  void restrict(const double* y_full, double* y) const;
  /// The solver's index of full unknown v, or -1 when the reduction removed it.
  int solver_index(int v) const;
  /// The full index of the solver's unknown i.
  int full_index(int i) const { return kept_.at(i); }
  int nnz() const { return static_cast<int>(row_index_.size()); }
  const std::vector<std::string>& variable_names() const { return var_names_; }
  const std::vector<std::string>& equation_names() const { return eq_names_; }
  /// Per variable: is it a differential state (IDA's id = 1)?
  const std::vector<bool>& differential() const { return differential_; }
  /// Per variable: is it an algebraic unknown at derivative level — one whose value depends on
  /// some y' (an acceleration, a cut flow), as the BLT order of the index-1 system shows? Its
  /// Newton error is 1/h times the states', like y' itself (solver/ida_solver.cpp uses this).
  /// Also a second flow rate, and the cut flows and first flow rates where a massless body
  /// meets loads only (Assembler::classify): flows whose accuracy follows from the poses.
  const std::vector<bool>& derivative_level() const { return derivative_level_; }
  /// Per variable: is it an algebraic unknown no other equation reads — one the rest of the
  /// system does not depend on (an energy, a load's power, an open frame's pose)? Its Newton
  /// error cannot feed back, so the integrator need not test it (solver/ida_solver.cpp); every
  /// output is projected onto F = 0 anyway. Today's leaves are linear definitions with a unit
  /// coefficient (E_el − ½·qᵀ·K·q, R.T_b − …), so one Newton iteration settles them.
  const std::vector<bool>& leaf() const { return leaf_; }
  /// Start values of the solver's y (y' starts at zero).
  const std::vector<double>& start() const { return start_; }
  /// Index of a variable by its name (any alias of a frame potential works).
  /// @throws ModelError naming the closest names when there is no such variable.
  int find(const std::string& name) const;
  /// Index of a variable by its name, or -1.
  int try_find(const std::string& name) const;
  /// Owner component of equation i, for error messages.
  const Component* equation_owner(int i) const;

  /// CSC pattern of dF/dy + cj·dF/dy' (column pointers of size n + 1, row indices).
  const std::vector<int>& column_start() const { return col_start_; }
  const std::vector<int>& row_index() const { return row_index_; }

  Workspace make_workspace() const;
  /// r = F(t, y, y').
  void residual(double t, const double* y, const double* yp, double* r, Workspace& ws) const;
  /// values (CSC order) = dF/dy + cj·dF/dy', exact, by forward-mode AD per component.
  void jacobian(double t, double cj, const double* y, const double* yp, double* values,
                Workspace& ws) const;

  /// Recorded outputs: every frame's potentials and flows (under each frame's name, so a node's
  /// potentials appear once per frame) and every internal
  /// variable, named Modelica-style with 1-based indices.
  const std::vector<std::string>& output_names() const { return output_names_; }
  const std::vector<int>& output_variables() const { return output_vars_; }

  /// Derived outputs (Component::derived_output_names): computed from a full y where results are
  /// written, not solved for. An output index v >= full_size() (OutputSelection::variables)
  /// means derived output v − full_size().
  const std::vector<std::string>& derived_names() const { return derived_names_; }
  /// The derived outputs at the solution y (full_size()) into out (derived_names().size()).
  void derived_outputs(const double* y, double* out, Workspace& ws) const;

  /// Component::check_solution of every component at the solution y (full_size()): appends each
  /// warning with the component that raised it. Gathers into ws; for outputs, not for solving.
  void check_solution(const double* y, Workspace& ws,
                      std::vector<std::pair<const Component*, std::string>>& warnings) const;

  const StructureReport& structure() const { return report_; }
  /// Sorted times at which some input jumps; the solver restarts the integration there.
  const std::vector<double>& breakpoints() const { return breakpoints_; }

 private:
  friend class Assembler;
  /// How a full unknown follows from the solver's y: scale·y[col]; when col < 0 the assigned
  /// value Workspace::assigned[assigned]; when both are < 0 the constant `value`.
  struct Substitution {
    int col = -1;
    double scale = 1.0;
    double value = 0.0;
    int assigned = -1;
  };
  struct JacEntry {
    int local_eq, local_var, color, pos;
    double scale = 1.0;  ///< the local variable's Substitution::scale
  };
  struct DenseEntry {
    int row;  ///< index into Component::dense_equations()
    int local_var, pos;
    double scale = 1.0;
  };
  /// Columns of the extended Jacobian (Workspace::ext) are the solver's unknowns, then the
  /// assigned ones (size() + a); its rows the solver's equations, then the assigning ones.
  struct Slot {
    const Component* component;
    std::vector<int> global;           ///< local variable -> full variable
    std::vector<Substitution> gather;  ///< local variable -> its value from the solver's y
    std::vector<bool> differential;
    /// Dummy derivatives (index reduction of closed loops): the local variables from
    /// n_local() on are virtual, one per loop coordinate the assembler made algebraic; virtual
    /// k stands for the y' of local dummy_target[k], an algebraic unknown of its own. `global`,
    /// `gather` and `differential` cover them too; the component's Eval sees them as its y'.
    std::vector<int> dummy_target;
    /// First equation in the full numbering until the reduction, then in the solver's; -1 when
    /// the reduction removed or assigned some of the component's equations (then `row` places
    /// each).
    int eq_offset = 0;
    /// local equation -> row of the extended Jacobian (a solver equation when < size(), an
    /// assigning one above), or -1 (removed)
    std::vector<int> row;
    bool active = true;       ///< false when no equation of it is the solver's: no residual pass
    bool in_jacobian = true;  ///< false when no equation of it is left or assigning
    /// Structurally orthogonal columns (no equation uses two of them) share a colour and so one
    /// AD direction: the Jacobian takes ceil(n_colors / kChunk) evaluations, not n_local / kChunk.
    std::vector<std::pair<int, int>> seeds;  ///< (colour, local variable), sorted by colour
    int n_colors = 0;
    std::vector<JacEntry> jac;  ///< sorted by colour
    /// Entries of the component's dense rows (Component::dense_equations), which the colouring
    /// leaves out: Component::dense_jacobian gives them.
    std::vector<DenseEntry> dense_jac;
    int n_dense = 0;
  };
  /// A node's 6 sums in the full numbering (index and pattern stages).
  struct ConnectionSum {
    std::vector<int> flows;  ///< first flow variable (f[1]) of each frame of the set
    int eq_offset = 0;
  };
  /// One sum Σ terms = 0 the solver keeps (row < size()) or one that assigns (assigned >= 0:
  /// the term that is the assigned unknown becomes −Σ the others).
  struct SumRow {
    int row = -1;  ///< row of the extended Jacobian
    int assigned = -1;
    std::vector<Substitution> terms;
    std::vector<int> pos;  ///< position of each term in the extended Jacobian
  };
  /// Assignments of one component at one level (no member reads another's unknown): one
  /// evaluation with the members' unknowns at 0 gives each r_i = c_i·0 + g_i, and the unknown
  /// is −g_i / c_i. The reduce stage assigns only equations affine in their unknown with a
  /// constant coefficient c_i, so this is exact. A sum row assigns alone (slot < 0).
  struct AssignGroup {
    int slot = -1;     ///< index into slots_, or -1
    int sum_row = -1;  ///< index into sum_rows_ when slot < 0
    struct Member {
      int local_eq, local_var, assigned;
      double coefficient;
    };
    std::vector<Member> members;
  };
  /// dv = −D⁻¹·C row by row and J = A + B·dv, the assigned unknowns' elimination from the
  /// extended Jacobian (scatter stage): ext positions p, dv indices s and d.
  struct Elimination {
    struct Fma {
      int p, s, d;  ///< out[d] −= ext[p]·dv[s] (dv rows) or values[d] += ext[p]·dv[s] (B·dv)
    };
    int n_ext = 0;
    std::vector<std::pair<int, int>> copy;   ///< (ext position, solver position): A
    std::vector<int> dv_start;               ///< per assigned unknown, its row of dv
    std::vector<int> c_start;                ///< per assigned unknown, its range of c_ops
    std::vector<std::pair<int, int>> c_ops;  ///< dv[d] −= ext[p]
    std::vector<int> d_start;                ///< per assigned unknown, its range of d_ops
    std::vector<Fma> d_ops;
    std::vector<int> pivot;  ///< ext position of each assigned unknown's own coefficient
    std::vector<Fma> b_ops;
  };
  /// Runs the assignments in order: Workspace::assigned from the solver's y and y'.
  void assign(double t, const double* y, const double* yp, Workspace& ws) const;
  void eliminate(double* values, Workspace& ws) const;

  int n_ = 0;
  /// The Model's components, owned with it (Model::share_components): the slots point into them.
  std::shared_ptr<const void> model_components_;
  /// Components the assembler added (the LoopCut of every closed loop); the rest are the Model's.
  std::vector<std::unique_ptr<Component>> owned_;
  std::vector<Substitution> subst_;      ///< per full variable
  std::vector<int> kept_;                ///< solver variable -> full variable
  std::vector<std::string> full_names_;  ///< per full variable
  std::vector<Slot> slots_;
  std::vector<ConnectionSum> sums_;  ///< full numbering, until the reduction
  std::vector<SumRow> sum_rows_;     ///< after it
  int n_assigned_ = 0;
  std::vector<AssignGroup> groups_;  ///< in evaluation order
  Elimination elimination_;
  std::vector<std::string> var_names_, eq_names_;
  std::vector<const Component*> eq_owner_;
  std::vector<bool> differential_, derivative_level_, leaf_;
  std::vector<double> start_;
  std::vector<int> col_start_, row_index_;
  std::vector<std::string> output_names_;
  std::vector<std::string> derived_names_;
  std::vector<std::pair<int, int>> derived_slots_;  // (slot, first derived output) per component
  std::vector<int> output_vars_;
  std::vector<std::pair<std::string, int>> aliases_;  ///< sorted alias name -> variable
  int max_local_ = 0, max_eq_ = 0;
  std::size_t max_dense_ = 0;  ///< largest n_dense·n_local of a slot
  ScratchSize max_scratch_;    ///< largest Component::scratch_size(), count by count
  StructureReport report_;
  std::vector<double> breakpoints_;
};

}  // namespace flexframe
