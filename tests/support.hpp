// tests/support.hpp — helpers shared by the tests: run a model into memory, independent closed
// forms, finite differences.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "flexframe/core/assembler.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "models/registry.hpp"

namespace flexframe::test {

/// Complete elliptic integral of the first kind K(k), modulus k, by the arithmetic-geometric mean.
inline double elliptic_K(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return 3.14159265358979323846 / (2.0 * a);
}

/// Tight tolerances (rtol 1e-10, atol 1e-12) for comparisons with closed forms.
inline SolverOptions tight(double t_end, double dt_out = 1e-2) {
  SolverOptions o;
  o.t_end = t_end;
  o.dt_out = dt_out;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

/// A simulated trajectory held in memory.
struct Trajectory {
  std::vector<double> t;
  std::vector<std::vector<double>> y, yp;
  const Dae* dae = nullptr;
  SolverStats stats;
  /// Value of the variable `name` at output k. Fails the test if the name is unknown.
  double operator()(const std::string& name, std::size_t k) const;
  std::vector<double> series(const std::string& name) const;
};

/// Pose and velocities of a frame at output k: r_0, v_0 (world), w (frame), T (world -> frame).
struct FrameState {
  Vec3d r, v, w;
  Mat3d T;
};
FrameState frame_state(const Trajectory& tr, const std::string& frame, std::size_t k);

/// A model built and assembled, kept alive together with its Dae.
struct Assembled {
  std::unique_ptr<Model> model;
  Dae dae;
};

/// Parameter settings {name, value} of a registered model.
using Params = std::vector<std::pair<std::string, double>>;

Assembled assemble_named(const std::string& name, const Params& sets = {},
                         const AssembleOptions& options = {});
Trajectory simulate_into_memory(const Dae& dae, const SolverOptions& o);

/// Times where `x` crosses zero going downwards, located on the cubic Hermite interpolant
/// through the samples and their derivatives `xd`.
std::vector<double> downward_zero_crossings(const std::vector<double>& t,
                                            const std::vector<double>& x,
                                            const std::vector<double>& xd);

/// A non-consistent state for a Jacobian check: dae.start() plus spread·u and yp = u, u uniform
/// in [−1, 1] from std::mt19937(seed); differential unknowns get differential_spread instead
/// when it is given (a beam's deformations must stay small).
struct PerturbedState {
  std::vector<double> y, yp;
};
PerturbedState perturbed_state(const Dae& dae, unsigned seed, double spread,
                               double differential_spread = -1.0);

/// Largest |J_ad − J_fd| / (1 + |J_fd|) over every (row, column), pattern and off-pattern, with
/// J_fd the central difference of F along (e_j, cj·e_j) at (t, y, yp).
double jacobian_mismatch(const Dae& dae, double t, double cj, const std::vector<double>& y,
                         const std::vector<double>& yp);

/// As jacobian_mismatch(), but each row's difference relative to the largest |J_fd| of that row
/// (1 for an empty row): rows of very different sizes (a beam's elastic rows carry E·I ~ 1e4
/// next to kinematic rows of order 1) are each compared on their own scale.
double row_scaled_jacobian_mismatch(const Dae& dae, double t, double cj,
                                    const std::vector<double>& y, const std::vector<double>& yp);

/// Writes `text` as the whole file `path`.
void write_text(const std::string& path, const std::string& text);

/// Multiplies every entry of the Matrix Market file `path` by `factor`, each written with 17
/// digits (the first two lines, banner and size, stay as they are).
void scale_entries(const std::string& path, double factor);

}  // namespace flexframe::test
