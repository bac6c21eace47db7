// flexframe/solver/linear_modes.hpp — the eigenvalues of a DAE linearised about a solution.
//
// F(t, y, y') = 0 linearised at (y, y' = 0): F_y·δy + F_y'·δẏ = 0, and δy = v·e^{λt} gives the
// generalized eigenproblem F_y·v = −λ·F_y'·v. Its finite eigenvalues are the motion's: a
// structure's λ = −ζω ± iω·√(1 − ζ²), the algebraic equations (F_y' rows of zeros) add infinite
// ones, which are left out. Dense shift-and-invert, M = −(F_y + σ·F_y')⁻¹·F_y' (μ = 1/(λ − σ)) with
// Eigen's real Schur solver (the QZ of GeneralizedEigenSolver did not converge on some beams): for
// the small models a frequency check needs, O(n³).
#pragma once

#include <complex>
#include <vector>

#include "flexframe/core/dae.hpp"

namespace flexframe {

struct LinearMode {
  std::complex<double> lambda;  ///< eigenvalue [1/s]
  double frequency = 0.0;       ///< undamped natural frequency |λ|/(2π) [Hz]
  double damping = 0.0;         ///< damping ratio −Re λ/|λ|
};

/// The finite eigenvalues of the DAE linearised at the solver's y (dae.size()) with y' = 0, at
/// time t: one per conjugate pair (Im λ >= 0), sorted by frequency.
/// @throws std::invalid_argument if y has the wrong size.
std::vector<LinearMode> linear_modes(const Dae& dae, double t, const std::vector<double>& y);

}  // namespace flexframe
