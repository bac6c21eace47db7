// flexframe/flexframe.hpp — everything a model needs in one include: the core (Model, connect,
// assemble, Dae), every component and the solvers. Link flexframe::flexframe.
//
//   #include <flexframe/flexframe.hpp>
//   flexframe::Model m;  …  flexframe::simulate(flexframe::assemble(m), options, output);
//
// The headers one by one, for a faster build or a narrower dependency:
//   flexframe/core/…        flexframe::core        (Eigen only)
//   flexframe/components/…  flexframe::components  (on flexframe::core)
//   flexframe/solver/…      flexframe::solver      (on flexframe::core; SUNDIALS and KLU private)
#pragma once

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fe_body.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/fixed_rotation.hpp"
#include "flexframe/components/fixed_translation.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/components/revolute.hpp"
#include "flexframe/components/rigid_body.hpp"
#include "flexframe/components/stiff_beam.hpp"
#include "flexframe/core/assembler.hpp"
#include "flexframe/core/dae.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/model.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/time_function.hpp"
#include "flexframe/solver/fixed_step.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "flexframe/solver/linear_modes.hpp"
#include "flexframe/version.hpp"
