// solver/sundials_handles.hpp — RAII owners of SUNDIALS objects (internal to solver/).
#pragma once

#include <ida/ida.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <memory>
#include <type_traits>

#include "flexframe/core/dae.hpp"
#include "flexframe/core/errors.hpp"

namespace flexframe::detail {

struct ContextFree {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverFree {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct IdaFree {
  void operator()(void* mem) const { IDAFree(&mem); }
};
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using LinearSolver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverFree>;
using Ida = std::unique_ptr<void, IdaFree>;

inline Context make_context() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw SolverError("SUNContext_Create failed");
  return Context(ctx);
}

/// Writes the CSC pattern into J (IDA zeroes a sparse matrix, index arrays included).
inline void load_pattern(const Dae& dae, SUNMatrix J) {
  std::copy(dae.column_start().begin(), dae.column_start().end(), SM_INDEXPTRS_S(J));
  std::copy(dae.row_index().begin(), dae.row_index().end(), SM_INDEXVALS_S(J));
}

}  // namespace flexframe::detail
