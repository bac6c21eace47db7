#include "klu.hpp"

#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

namespace flexframe {

int klu_factor_afresh(SUNLinearSolver S, SUNMatrix A) {
  auto* c = static_cast<SUNLinearSolverContent_KLU>(S->content);
  sunindextype* col_start = SUNSparseMatrix_IndexPointers(A);
  sunindextype* row_index = SUNSparseMatrix_IndexValues(A);
  if (c->symbolic == nullptr) {  // the ordering depends on the pattern only: once per solver
    c->symbolic = sun_klu_analyze(SUNSparseMatrix_NP(A), col_start, row_index, &c->common);
    if (c->symbolic == nullptr) return c->last_flag = SUNLS_PACKAGE_FAIL_UNREC;
  }
  // the values with fresh pivots, as SUNDIALS' first setup does (not klu_refactor's old ones)
  if (c->numeric != nullptr) sun_klu_free_numeric(&c->numeric, &c->common);
  c->numeric =
      sun_klu_factor(col_start, row_index, SUNSparseMatrix_Data(A), c->symbolic, &c->common);
  // SUNDIALS' setup would redo the analysis at its next call after a first_factorize
  c->first_factorize = 0;
  if (c->numeric == nullptr) return c->last_flag = SUNLS_PACKAGE_FAIL_UNREC;
  return c->last_flag = SUNLS_SUCCESS;
}

void factor_afresh_at_every_setup(SUNLinearSolver S) {
  // ops is allocated per solver (SUNLinSolNewEmpty), so this changes S alone
  S->ops->setup = klu_factor_afresh;
}

}  // namespace flexframe
