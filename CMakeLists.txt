cmake_minimum_required(VERSION 3.22)
project(flexframe VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
option(FLEXFRAME_WERROR "Treat warnings as errors" ON)
option(FLEXFRAME_TESTS "Build the tests" ON)
option(FLEXFRAME_BENCH "Build the benchmarks" ON)
option(FLEXFRAME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# a sanitizer build brings its own flags (below) and keeps assertions: no default build type
if(NOT CMAKE_BUILD_TYPE AND NOT FLEXFRAME_SANITIZE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
if(FLEXFRAME_SANITIZE)
  # -O1 keeps the sanitized test suite fast enough for CI, -g1 gives reports their source lines
  # at a fraction of -g's build time; every UBSan report is an error
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FLEXFRAME_WERROR)
  add_compile_options(-Werror)
endif()

# ---- dependencies (Debian packages, see scripts/install-deps.sh)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(SUNDIALS_INCLUDE_DIR ida/ida.h REQUIRED)
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib sundials_ida sundials_nvecserial sundials_sunmatrixsparse sundials_sunlinsolklu klu)
  find_library(LIB_${lib} ${lib} REQUIRED)
endforeach()

# ---- the library: core, components, solver
add_library(flexframe_core
  core/assembler.cpp
  core/component.cpp
  core/csv_writer.cpp
  core/dae.cpp
  core/graph.cpp
  core/loop_closure.cpp
  core/loop_cut.cpp
  core/math.cpp
  core/model.cpp
  core/text.cpp
  core/time_function.cpp
  components/beam/cross_section.cpp
  components/beam/invariants.cpp
  components/dyn_beam.cpp
  components/modal.cpp
  components/fe_body.cpp
  components/stiff_beam.cpp
  components/flexible_body.cpp
  components/fixed.cpp
  components/fixed_translation.cpp
  components/forces.cpp
  components/frame_equations.cpp
  components/joint_axis.cpp
  components/prismatic.cpp
  components/revolute.cpp
  components/rigid_body.cpp
  solver/explicit_rk.cpp
  solver/fixed_step.cpp
  solver/genalpha.cpp
  solver/ida_solver.cpp
  solver/klu.cpp
  solver/linear_modes.cpp
  solver/newton.cpp)
target_include_directories(flexframe_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexframe_core PUBLIC Eigen3::Eigen)
target_include_directories(flexframe_core PRIVATE ${SUNDIALS_INCLUDE_DIR} ${KLU_INCLUDE_DIR})
target_link_libraries(flexframe_core PRIVATE
  ${LIB_sundials_ida} ${LIB_sundials_nvecserial} ${LIB_sundials_sunmatrixsparse}
  ${LIB_sundials_sunlinsolklu} ${LIB_klu})

# ---- named models
add_library(flexframe_models
  models/registry.cpp
  models/pendulum.cpp
  models/free_fall.cpp
  models/sliding_mass.cpp
  models/pendulum_chain.cpp
  models/spin_up.cpp
  models/thesis.cpp
  models/loops.cpp
  models/stiff_beam_load.cpp
  models/thesis_report.cpp
  models/modal_reference.cpp
  models/bare_ode.cpp)
target_link_libraries(flexframe_models PUBLIC flexframe_core)

# ---- command line
find_package(CLI11 REQUIRED)
add_executable(flexframe app/main.cpp app/bench.cpp app/cli_common.cpp app/fe_cli.cpp app/plot.cpp)
target_link_libraries(flexframe PRIVATE flexframe_models CLI11::CLI11)
target_compile_definitions(flexframe PRIVATE FLEXFRAME_VERSION="${PROJECT_VERSION}")
add_executable(example_pendulum app/example_pendulum.cpp)
target_link_libraries(example_pendulum PRIVATE flexframe_core)

if(FLEXFRAME_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXFRAME_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
