cmake_minimum_required(VERSION 3.22)
project(flexframe VERSION 0.1.0 LANGUAGES CXX)

# ---- options. As a subproject (add_subdirectory, FetchContent) flexframe builds its libraries
# only, takes the parent's build type and compiler flags, and keeps its warnings to itself.
option(FLEXFRAME_BUILD_CLI "Build the flexframe command-line tool (needs CLI11)" ${PROJECT_IS_TOP_LEVEL})
option(FLEXFRAME_BUILD_TESTS "Build the tests (needs GoogleTest)" ${PROJECT_IS_TOP_LEVEL})
option(FLEXFRAME_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(FLEXFRAME_WERROR "Treat warnings as errors" ${PROJECT_IS_TOP_LEVEL})
option(FLEXFRAME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLEXFRAME_WITH_MPI "Let `flexframe sweep` run under mpirun (needs an MPI, e.g. libopenmpi-dev)" ON)
# a sanitizer build brings its own flags (below) and keeps assertions: no default build type
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES
   AND NOT FLEXFRAME_SANITIZE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

# these apply to flexframe's own targets (this directory and below), never to a parent project's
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

include(GNUInstallDirs)

# ---- dependencies (Debian packages, see scripts/install-deps.sh)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(cmake/flexframeDependencies.cmake)  # SUNDIALS IDA and KLU, for flexframe::solver only
if(NOT flexframe_solver_deps_FOUND)
  message(FATAL_ERROR "flexframe needs ${flexframe_solver_deps_MISSING} (Debian: libsundials-dev "
                      "libsuitesparse-dev; see scripts/install-deps.sh)")
endif()

# ---- the libraries. Each has its own include root, so the build enforces the one-way
# dependencies: core sees Eigen only; components and solver see core; nothing sees the solver's
# SUNDIALS and KLU. Static by default (BUILD_SHARED_LIBS=ON for shared).
function(flexframe_library name)
  add_library(flexframe_${name} ${ARGN})
  add_library(flexframe::${name} ALIAS flexframe_${name})
  # 0.x: a minor version may break the ABI, so the soname carries it
  set_target_properties(flexframe_${name} PROPERTIES EXPORT_NAME ${name}
    POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_compile_features(flexframe_${name} PUBLIC cxx_std_17)
  target_include_directories(flexframe_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

flexframe_library(core
  core/assembler.cpp
  core/component.cpp
  core/result_reader.cpp
  core/results.cpp
  core/dae.cpp
  core/graph.cpp
  core/loop_closure.cpp
  core/loop_cut.cpp
  core/math.cpp
  core/model.cpp
  core/output_file.cpp
  core/text.cpp
  core/time_function.cpp)
target_link_libraries(flexframe_core PUBLIC Eigen3::Eigen)
# <flexframe/version.hpp>
configure_file(cmake/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/include/flexframe/version.hpp @ONLY)
target_include_directories(flexframe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>)

flexframe_library(components
  components/beam/cross_section.cpp
  components/beam/invariants.cpp
  components/dyn_beam.cpp
  components/fe_body.cpp
  components/fixed.cpp
  components/fixed_rotation.cpp
  components/fixed_translation.cpp
  components/flexible_body.cpp
  components/forces.cpp
  components/frame_equations.cpp
  components/joint_axis.cpp
  components/modal.cpp
  components/prismatic.cpp
  components/revolute.cpp
  components/rigid_body.cpp
  components/stiff_beam.cpp)
target_link_libraries(flexframe_components PUBLIC flexframe_core)

flexframe_library(solver
  solver/explicit_rk.cpp
  solver/fixed_step.cpp
  solver/genalpha.cpp
  solver/ida_solver.cpp
  solver/klu.cpp
  solver/linear_modes.cpp
  solver/newton.cpp)
target_link_libraries(flexframe_solver PUBLIC flexframe_core PRIVATE flexframe_private::solver_deps)

# the umbrella: all three, and <flexframe/flexframe.hpp>
add_library(flexframe_flexframe INTERFACE)
add_library(flexframe::flexframe ALIAS flexframe_flexframe)
set_target_properties(flexframe_flexframe PROPERTIES EXPORT_NAME flexframe)
target_include_directories(flexframe_flexframe INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flexframe_flexframe INTERFACE flexframe_components flexframe_solver)

# ---- the package: find_package(flexframe) gives flexframe::core, ::components, ::solver and
# ::flexframe
include(CMakePackageConfigHelpers)
set(FLEXFRAME_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/flexframe)
install(TARGETS flexframe_core flexframe_components flexframe_solver flexframe_flexframe
        EXPORT flexframeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/ components/include/ solver/include/ include/
                  ${CMAKE_CURRENT_BINARY_DIR}/generated/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(EXPORT flexframeTargets NAMESPACE flexframe:: DESTINATION ${FLEXFRAME_CMAKE_DIR})
get_target_property(_solver_type flexframe_solver TYPE)
if(_solver_type STREQUAL "STATIC_LIBRARY")
  set(FLEXFRAME_SOLVER_STATIC TRUE)
else()
  set(FLEXFRAME_SOLVER_STATIC FALSE)
endif()
configure_package_config_file(cmake/flexframeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/flexframeConfig.cmake INSTALL_DESTINATION ${FLEXFRAME_CMAKE_DIR})
# 0.x: a minor version may change the API
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexframeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexframeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/flexframeConfigVersion.cmake
              cmake/flexframeDependencies.cmake
        DESTINATION ${FLEXFRAME_CMAKE_DIR})
install(FILES LICENSE README.md CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# ---- named models (the command line's, the tests' and the benchmarks'; not installed)
if(FLEXFRAME_BUILD_CLI OR FLEXFRAME_BUILD_TESTS OR FLEXFRAME_BUILD_BENCH)
  add_library(flexframe_models STATIC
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
    models/bare_ode.cpp
    models/scene.cpp)
  target_include_directories(flexframe_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # scene files (models/scene.hpp) are read with nlohmann/json
  find_package(nlohmann_json 3.9 REQUIRED)
  target_link_libraries(flexframe_models PUBLIC flexframe::flexframe PRIVATE nlohmann_json::nlohmann_json)
endif()

# ---- command line
if(FLEXFRAME_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  find_package(Threads REQUIRED)
  # the subcommands' logic, in a library of its own: the program and the tests link it, so each
  # source is compiled once
  add_library(flexframe_app STATIC app/bench.cpp app/cli_common.cpp app/fe_cli.cpp app/plot.cpp
                                   app/progress.cpp app/sweep.cpp app/view.cpp)
  target_link_libraries(flexframe_app PUBLIC flexframe_models CLI11::CLI11 Threads::Threads)
  add_executable(flexframe app/main.cpp)
  target_link_libraries(flexframe PRIVATE flexframe_app)
  # `flexframe view`: the viewer page with three.js (npm ci in viewer/, scripts/install-deps.sh)
  # inlined at build time, carried by the program so that the pages it writes open offline
  set(FLEXFRAME_THREE_JS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_modules/three/build/three.module.js)
  if(EXISTS ${FLEXFRAME_THREE_JS})
    set(page ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.html)
    add_custom_command(OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/viewer/template.html
              -DVIEWER_JS=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js
              -DTHREE_JS=${FLEXFRAME_THREE_JS} -DOUT=${page}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/make-viewer-page.cmake
      DEPENDS viewer/template.html viewer/viewer.js ${FLEXFRAME_THREE_JS}
              viewer/node_modules/three/build/three.core.js cmake/make-viewer-page.cmake
      COMMENT "Inlining three.js into the viewer page")
    add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp
      COMMAND ${CMAKE_COMMAND} -DINPUT=${page} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp
              -DNAME=kViewerPage -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed-text.cmake
      DEPENDS ${page} cmake/embed-text.cmake
      COMMENT "Embedding the viewer page")
    target_sources(flexframe_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
    target_compile_definitions(flexframe_app PRIVATE FLEXFRAME_HAVE_VIEWER)
    set(FLEXFRAME_HAVE_VIEWER ON)
  else()
    message(WARNING "flexframe: three.js not found at ${FLEXFRAME_THREE_JS}: `flexframe view` "
                    "writes VTK only (run scripts/install-deps.sh, which runs npm ci in viewer/)")
    set(FLEXFRAME_HAVE_VIEWER OFF)
  endif()
  # `flexframe sweep` under mpirun: OpenMPI (libopenmpi-dev) when found, else threads only
  if(FLEXFRAME_WITH_MPI)
    set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, without the deprecated C++ bindings
    find_package(MPI COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    target_link_libraries(flexframe_app PUBLIC MPI::MPI_CXX)
    target_compile_definitions(flexframe_app PRIVATE FLEXFRAME_HAVE_MPI)
  else()
    message(STATUS "flexframe: no MPI (libopenmpi-dev): `flexframe sweep` runs in threads only")
  endif()
  # an installed command line finds shared flexframe libraries beside it, in ../lib
  set_target_properties(flexframe PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS flexframe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(FLEXFRAME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXFRAME_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
