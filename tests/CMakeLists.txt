find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(dg_catch_main OBJECT catch_main.cpp)
target_link_libraries(dg_catch_main PUBLIC Catch2::Catch2)

# The shared fixtures live beside the project (../shared/fixtures); tests skip when absent.
get_filename_component(DG_FIXTURES ${CMAKE_SOURCE_DIR}/../shared/fixtures ABSOLUTE)
# A checkout elsewhere (a git worktree) can point to them: -DDG_FIXTURES_OVERRIDE=/path/to/fixtures.
set(DG_FIXTURES_OVERRIDE "" CACHE PATH "the shared test fixtures (default: ../shared/fixtures beside the source)")
if(DG_FIXTURES_OVERRIDE)
  set(DG_FIXTURES ${DG_FIXTURES_OVERRIDE})
endif()

# One executable per area: tests/<area>/test_*.cpp (test files are named test_<subject>.cpp;
# helpers shared within an area are headers).
#   lib     - `deepgesture` (float) or `deepgesture_f64` (double, for gradient checks)
#   THREADS - thread counts (DG_THREADS) to run the area at. The first count registers every
#             test case with ctest on its own ("area[tN]: name"); each further count runs the
#             whole executable once ("area[tN]: all"), since Catch's discovery runs once per target.
function(dg_test_area area lib)
  cmake_parse_arguments(ARG "" "" "THREADS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.cpp)
  file(GLOB _all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  list(REMOVE_ITEM _all ${_src})
  if(_all)
    message(FATAL_ERROR "tests/${area}: name test files test_<subject>.cpp (not built otherwise): ${_all}")
  endif()
  if(NOT _src)
    return()
  endif()
  set(exe test_${area})
  add_executable(${exe} ${_src} $<TARGET_OBJECTS:dg_catch_main>)
  target_link_libraries(${exe} PRIVATE ${lib} Catch2::Catch2)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/apps/common)
  target_compile_definitions(${exe} PRIVATE
    DG_FIXTURES_DIR="${DG_FIXTURES}"
    DG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DG_BINARY_DIR="${CMAKE_BINARY_DIR}"
    DG_VERSION_STRING="${PROJECT_VERSION}")
  if(NOT ARG_THREADS)
    set(ARG_THREADS 2)
  endif()
  list(POP_FRONT ARG_THREADS first)
  # --warn NoTests: a test spec that matches no case fails instead of passing silently.
  catch_discover_tests(${exe}
    TEST_PREFIX "${area}[t${first}]: "
    EXTRA_ARGS --warn NoTests
    PROPERTIES ENVIRONMENT "DG_THREADS=${first};OMP_WAIT_POLICY=PASSIVE"
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  foreach(nt ${ARG_THREADS})
    add_test(NAME "${area}[t${nt}]: all" COMMAND ${exe} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties("${area}[t${nt}]: all" PROPERTIES ENVIRONMENT "DG_THREADS=${nt};OMP_WAIT_POLICY=PASSIVE")
  endforeach()
endfunction()

dg_test_area(tensor    deepgesture     THREADS 2 1)
dg_test_area(autograd  deepgesture_f64 THREADS 2 1)
dg_test_area(nn        deepgesture_f64 THREADS 2 1)
dg_test_area(model     deepgesture     THREADS 2)
dg_test_area(diffusion deepgesture     THREADS 2)
dg_test_area(data      deepgesture     THREADS 2)
dg_test_area(apps      dg_app_common   THREADS 2)
# test_usage runs every program's --help.
add_dependencies(test_apps dg-prepare dg-train dg-sample dg-forward dg-demo dg-render dg-import dg-eval dg-bench)
# dg-eval: the metrics (src/eval) and the learning run (apps/common/learning_eval).
dg_test_area(eval      dg_app_common   THREADS 2)
add_dependencies(test_eval dg-eval dg-train)
dg_test_area(render    deepgesture_render THREADS 2)
if(TARGET test_render)
  add_dependencies(test_render dg-render)  # its tests run the program
endif()

# dg-train under mpirun (tests/apps/test_dg_train_mpi.cpp; it skips when the build has no MPI).
if(DG_MPI AND TARGET test_apps)
  target_compile_definitions(test_apps PRIVATE DG_HAVE_MPI=1 DG_MPIEXEC_PATH="${MPIEXEC_EXECUTABLE}")
endif()

# Malformed inputs, full disks and killed writers (tests/robust): library readers in-process,
# the programs as programs.
dg_test_area(robust    dg_app_common   THREADS 2)
if(TARGET test_robust)
  add_dependencies(test_robust dg-train dg-prepare dg-sample dg-render dg-eval)
endif()
# The fuzz targets (fuzz/), each for $DG_FUZZ_SECONDS (default 15) from the seeds dg-fuzz-seeds
# writes, in their own clang build of the readers (scripts/fuzz.sh; a few minutes cold, ccache):
# about 2 minutes of one core besides the build.
# Skipped without clang. Label "fuzz": `ctest -LE fuzz` leaves it out. It starts first (COST) so
# it overlaps the other tests.
add_executable(dg-fuzz-seeds ${CMAKE_SOURCE_DIR}/fuzz/make_seeds.cpp)
target_link_libraries(dg-fuzz-seeds PRIVATE deepgesture)
if(NOT DG_FUZZ)
  add_test(NAME fuzz COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(fuzz PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz TIMEOUT 3600 COST 1000
                       ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_SOURCE_DIR}/build-fuzz;FUZZ_SEEDS_PROGRAM=$<TARGET_FILE:dg-fuzz-seeds>")
endif()

# WavLM at the real Large shapes (1.26 GB of random weights written by PyTorch, a minute on 2
# cores): its own test with label "large", so `ctest -LE large` leaves it out.
add_test(NAME "model[t2]: WavLM Large shapes" COMMAND test_model "[large]" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties("model[t2]: WavLM Large shapes" PROPERTIES LABELS large
                     ENVIRONMENT "DG_THREADS=2;OMP_WAIT_POLICY=PASSIVE")

# Discovery: every Catch test case is a ctest test under its exact name (no ';' in names).
add_test(NAME test_discovery COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DCTEST=${CMAKE_CTEST_COMMAND}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_discovery.cmake)

# Layering: nothing includes a layer above its own.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/src
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)

# Hand-written vector code compiles for a portable (-DDG_NATIVE=OFF) x86-64 build too.
get_target_property(_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME portable_compile COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/src -DCXX=${CMAKE_CXX_COMPILER}
         "-DEIGEN=${_eigen_include}" -DPROCESSOR=${CMAKE_SYSTEM_PROCESSOR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_portable_compile.cmake)

# The fuzz run's classifier of libhdf5-internal findings, on reports in libFuzzer's real layout
# (runs without the clang fuzz build).
add_test(NAME fuzz_classifier COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fuzz_classifier.cmake)
