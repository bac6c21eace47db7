find_package(GTest REQUIRED)
include(GoogleTest)

add_library(flexframe_test_support STATIC support.cpp)
target_link_libraries(flexframe_test_support PUBLIC flexframe_models GTest::gtest)
target_include_directories(flexframe_test_support PUBLIC ${PROJECT_SOURCE_DIR})

# One executable per test file: tests/<dir>/<name>_test.cpp -> <name>_test, its tests labelled
# <dir>. LONG lists the tests (as --gtest_filter patterns) that only repeat code paths at length:
# physics over long runs or large models, whose residuals, Jacobians, steps and writers shorter
# tests already take. They are labelled `long`, and the sanitizer half of CI (.ci/run) leaves
# them out: under AddressSanitizer at -O1 a run is 10 to 15 times slower and finds nothing a
# short run of the same code would not. LONG "*" marks a whole file, which a sanitizer build
# then does not build at all.
function(flexframe_test dir name)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "LONG")
  if(FLEXFRAME_SANITIZE AND arg_LONG STREQUAL "*")
    message(STATUS "flexframe: ${name}_test is not built with the sanitizers: all its tests are long")
    return()
  endif()
  add_executable(${name}_test ${dir}/${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE flexframe_test_support GTest::gmock GTest::gtest_main)
  if(NOT arg_LONG)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
  elseif(arg_LONG STREQUAL "*")
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)
  else()
    list(JOIN arg_LONG ":" long)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 TEST_FILTER "-${long}"
                         PROPERTIES LABELS ${dir})
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 TEST_FILTER "${long}"
                         PROPERTIES LABELS long)
  endif()
endfunction()

flexframe_test(core graph)
flexframe_test(core jet)
flexframe_test(core math)
flexframe_test(core assembler)
flexframe_test(core jacobian)
flexframe_test(core allocation)
flexframe_test(core results)
# count malloc, calloc and realloc as well as operator new (Eigen's temporaries use malloc)
target_link_options(allocation_test PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
# evaluates one Dae from two std::threads
find_package(Threads REQUIRED)
flexframe_test(core output_file)
flexframe_test(core reentrant)
target_link_libraries(reentrant_test PRIVATE Threads::Threads)
flexframe_test(components kinematics)
flexframe_test(components residuals)
flexframe_test(components beam LONG BeamStatics.DampedMotionSettlesOnTheClosedFormsByOneSecond)
flexframe_test(components modal_beam LONG ModalBeam.AutoMeetsItsTargetOnTheTipHistory
               ModalBeam.TipHistoryFollowsTheFullBeam)
flexframe_test(components fe_body LONG FeBody.ABeamReadFromFilesMovesAsTheDynBeam)
flexframe_test(components geometric_stiffness)
flexframe_test(components stiff_beam LONG StiffBeam.TipMassOscillatesAtTheCantileverFrequency)
flexframe_test(components fixed_rotation)
flexframe_test(components node_outputs)
flexframe_test(models reduction LONG Reduction.ReducedAndFullHistoriesAgreeWithDampingOn)
flexframe_test(models pendulum)
flexframe_test(models default_tolerance)
flexframe_test(models free_fall)
flexframe_test(models sliding_mass)
flexframe_test(models articulated)
flexframe_test(models thesis LONG FlippedBeam.TranslationDrivenAtFrameBMovesLikeTheForwardOne
               BeamChain.AHundredBeamsAssembleAndRun MaterialDamping.TheThesisRayleighDampingDependsOnWhichEndIsFrameA)
flexframe_test(models free_beam LONG FreeBeam.ConservesEnergyMomentumAndAngularMomentum)
flexframe_test(models memory_scaling)
# counts live heap bytes: operator new is replaced in the test, the C allocator wrapped here
target_link_options(memory_scaling_test PRIVATE
  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free)
flexframe_test(models thesis_report LONG "*")  # the seven thesis runs, each test
flexframe_test(models solver_robustness
               LONG SolverRobustness.FourBeamChainUnderATorqueRampRunsAtEveryTolerance)
flexframe_test(models output_projection
               LONG OutputProjection.NeedsFewNewtonMatricesAndAboutTwoResidualsPerOutput)
flexframe_test(models bare_ode)
flexframe_test(models segmented_beam LONG SegmentedBeam.EqualsAChainOfSeparateBeams)
flexframe_test(models spin_up LONG KaneSpinUp.ChainOfTwentyBeamsWithoutStiffeningAgreesWithTheStiffenedBeam)
flexframe_test(models energy LONG EnergyBalance.UndampedChainWithATipBodySwingingUnderGravityConservesEnergy)
flexframe_test(models fixed_step LONG Rk4.StabilityLimitOnTheUndampedBeamIsTwoRootTwoOverOmegaMax)
flexframe_test(models loops LONG Loops.ReversedClampedClampedBeamMovesAsTheForwardOne
               Loops.FlexibleSliderCrankKeepsItsConstraints)
flexframe_test(models scene)
target_compile_definitions(scene_test PRIVATE FLEXFRAME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
flexframe_test(models modal_reference LONG ModalReference.MatchesTightIdaOnTheStepLoadedCantilever)

# the README's example, built in the tree (the package test below builds it against the install)
add_executable(example_pendulum ${PROJECT_SOURCE_DIR}/examples/pendulum.cpp)
target_link_libraries(example_pendulum PRIVATE flexframe::components flexframe::solver)
add_test(NAME ReadmeExampleRuns COMMAND example_pendulum)
set_tests_properties(ReadmeExampleRuns PROPERTIES LABELS app PASS_REGULAR_EXPRESSION "^0 0.5\n")

# The package as a user meets it: install this build into a fresh prefix, then configure, build
# and run examples/ against that prefix alone (find_package(flexframe), no source tree). A
# sanitizer build passes its flags on, since the installed libraries carry its instrumentation.
if(FLEXFRAME_SANITIZE)
  set(example_flags "-fsanitize=address,undefined -fno-sanitize-recover=all")
else()
  set(example_flags "")
endif()
add_test(NAME ExampleProjectBuildsAgainstTheInstalledPackage
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/example_project.sh ${CMAKE_COMMAND}
          ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/examples
          ${CMAKE_CURRENT_BINARY_DIR}/package-test ${CMAKE_INSTALL_LIBDIR} "${example_flags}")
# labelled long too: it builds and runs examples/ again, no code of its own under the sanitizers
set_tests_properties(ExampleProjectBuildsAgainstTheInstalledPackage PROPERTIES
  LABELS "package;long" TIMEOUT 600 PASS_REGULAR_EXPRESSION "example project: all checks passed")

if(NOT FLEXFRAME_BUILD_CLI)
  message(STATUS "flexframe: FLEXFRAME_BUILD_CLI is OFF, so the command-line tests are not built")
  return()
endif()
# the long ones of the command's tests (flexframe_test's LONG): the thesis's seven runs, runs that
# must last seconds to show a progress line, the benchmarks' studies, CalculiX, long comparisons
set(cli_long Cli.ThesisPrintsTheTablesAndDrawsTheFigures CliProgress.*)
set(bench_cli_long BenchWp.* BenchScaling.*)
set(fe_cli_long FeCli.CalculixCantileverAgreesWithBeamTheory)
set(method_cli_long MethodCli.GenalphaFollowsIdaOnTheThesisBeam)
set(validity_cli_long ValidityWarning.SixteenSegmentsDoNotWarn)
foreach(name cli bad_input hostile_input random_inputs validity_cli method_cli bench_cli fe_cli
             scene_cli plot_cli sweep_cli view_cli)
  flexframe_test(app ${name} LONG ${${name}_long})
  target_compile_definitions(${name}_test PRIVATE FLEXFRAME_EXE="$<TARGET_FILE:flexframe>")
  add_dependencies(${name}_test flexframe)
endforeach()
# the subcommands' functions on their own (axis_ticks, parse_sweep_set, beam_samples), besides
# the command
foreach(name plot_cli sweep_cli view_cli)
  target_link_libraries(${name}_test PRIVATE flexframe_app)
endforeach()
if(FLEXFRAME_HAVE_VIEWER)  # the command writes pages: its tests of them run
  target_compile_definitions(view_cli_test PRIVATE FLEXFRAME_HAVE_VIEWER_PAGE_TESTS)
endif()
foreach(name fe_cli scene_cli sweep_cli hostile_input)
  target_compile_definitions(${name}_test PRIVATE FLEXFRAME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# `mpirun -n 2 flexframe sweep` against the threaded sweep. Root (as CI runs) must be allowed
# explicitly by OpenMPI. In a sanitizer build OpenMPI's own allocations, which it keeps until
# exit, are not counted as leaks of ours (tests/app/lsan-openmpi.supp); the suppressions match
# only with full stacks (OpenMPI has no frame pointers: fast_unwind_on_malloc=0).
if(MPI_CXX_FOUND)
  add_test(NAME SweepUnderMpirunEqualsTheThreadedSweep
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_mpi.sh $<TARGET_FILE:flexframe>
            ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/sweep-mpi)
  set_tests_properties(SweepUnderMpirunEqualsTheThreadedSweep PROPERTIES LABELS app TIMEOUT 300
    PASS_REGULAR_EXPRESSION "sweep mpi: all checks passed"
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/app/lsan-openmpi.supp")
else()
  # seen in ctest's report as skipped, not silently absent
  add_test(NAME SweepUnderMpirunEqualsTheThreadedSweep
    COMMAND sh -c "echo 'built without MPI (libopenmpi-dev): nothing to test'; exit 77")
  set_tests_properties(SweepUnderMpirunEqualsTheThreadedSweep PROPERTIES SKIP_RETURN_CODE 77)
endif()
# `flexframe view` in headless Chromium (Debian's chromium, driven by playwright-core from npm)
# and its VTK series read back (tests/viewer/view_test.sh)
find_program(FLEXFRAME_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
find_program(FLEXFRAME_NODE node)
find_program(FLEXFRAME_CHROMIUM chromium)
if(FLEXFRAME_HAVE_VIEWER AND FLEXFRAME_NODE AND FLEXFRAME_CHROMIUM)
  add_test(NAME ViewerPageAnimatesInHeadlessChromium
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view_test.sh $<TARGET_FILE:flexframe>
            ${FLEXFRAME_NODE} ${FLEXFRAME_DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR}/viewer_page.html ${CMAKE_CURRENT_BINARY_DIR}/viewer-test)
  # long: the page's script runs in Chromium; the page's writing is view_cli_test's
  set_tests_properties(ViewerPageAnimatesInHeadlessChromium PROPERTIES LABELS "app;long" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "view test: all checks passed"
    ENVIRONMENT "FLEXFRAME_CHROMIUM=${FLEXFRAME_CHROMIUM}")
else()
  # seen in ctest's report as skipped, not silently absent
  add_test(NAME ViewerPageAnimatesInHeadlessChromium
    COMMAND sh -c "echo 'needs the viewer page (npm ci in viewer/), node and chromium: run scripts/install-deps.sh'; exit 77")
  set_tests_properties(ViewerPageAnimatesInHeadlessChromium PROPERTIES SKIP_RETURN_CODE 77)
endif()
# MAT v4 results read by an independent reader, scipy.io.loadmat. Debian's python3-scipy belongs
# to Debian's /usr/bin/python3; a python3 earlier in PATH (pyenv's, a venv's) may lack it.
find_program(FLEXFRAME_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME MatResultsReadByScipyEqualTheCsv
  COMMAND ${FLEXFRAME_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/app/mat_results.py
          $<TARGET_FILE:flexframe> ${CMAKE_CURRENT_BINARY_DIR}/mat-results
          ${PROJECT_SOURCE_DIR}/models/scenes/ForceXZTorqueXZ.json)
set_tests_properties(MatResultsReadByScipyEqualTheCsv PROPERTIES LABELS app
  PASS_REGULAR_EXPRESSION "mat results: all checks passed")
target_compile_definitions(random_inputs_test
  PRIVATE FLEXFRAME_RANDOM_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/app/data/random_inputs.txt")
# The command of issue 6, item 9 under a 256 MB address-space limit: it needs about 80 MB now,
# and a single dense N x N matrix at nelm 1000 (N = 6000) is 288 MB, so any return of quadratic
# memory fails with bad_alloc (the dense invariants needed 6.2 GB; they failed from nelm 300).
# Labelled memory-limit: ulimit -v cannot hold the shadow memory of AddressSanitizer, so a
# sanitizer build runs ctest -LE memory-limit (tests/models/memory_scaling_test.cpp checks the
# same growth there, by counting heap bytes).
add_test(NAME StructureAtNelm1000FitsIn256MB
  COMMAND sh -c "ulimit -v 262144 && exec \"$1\" structure ForceXZTorqueXZ --set nelm=1000"
          sh $<TARGET_FILE:flexframe>)
set_tests_properties(StructureAtNelm1000FitsIn256MB PROPERTIES LABELS "app;memory-limit"
  PASS_REGULAR_EXPRESSION "unknowns:  12119")
