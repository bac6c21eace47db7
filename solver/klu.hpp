// solver/klu.hpp — SUNLinSol_KLU with one symbolic analysis per sparsity pattern (internal to
// solver/).
//
// KLU works in two phases: klu_analyze orders the pattern (block triangular form, then COLAMD in
// each block) and depends on the pattern only; klu_factor computes L·U with partial pivoting
// inside that order. SUNDIALS' own setup analyses at the first setup after SUNLinSolInitialize or
// SUNLinSol_KLUReInit, and afterwards calls klu_refactor, which keeps the pivots of the first
// factorisation and only recomputes their values. The Dae's pattern never changes, so the
// analysis is needed once; the pivots, however, may go stale as cj moves the weight between the
// y and y' columns.
#pragma once

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace flexframe {

/// A fresh numeric factorisation of A by klu_factor (partial pivoting), keeping the symbolic
/// analysis of S: klu_analyze runs only when S has none yet. A's pattern must be the one that
/// was analysed (so it must not change for the life of S). Returns 0, or
/// SUNLS_PACKAGE_FAIL_UNREC when KLU fails (a singular matrix: common.singular_col names the
/// column).
int klu_factor_afresh(SUNLinearSolver S, SUNMatrix A);

/// Makes S (a SUNLinSol_KLU) factor afresh at every setup: its setup becomes
/// klu_factor_afresh(), so there is one klu_analyze per solver and one klu_factor per setup.
void factor_afresh_at_every_setup(SUNLinearSolver S);

}  // namespace flexframe
