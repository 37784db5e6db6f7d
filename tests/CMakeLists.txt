find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(dg_catch_main OBJECT catch_main.cpp)
target_link_libraries(dg_catch_main PUBLIC Catch2::Catch2)

# The shared fixtures live beside the project (../shared/fixtures); tests skip when absent.
get_filename_component(DG_FIXTURES ${CMAKE_SOURCE_DIR}/../shared/fixtures ABSOLUTE)

# One executable per area: tests/<area>/*.cpp.
#   lib     - `deepgesture` (float) or `deepgesture_f64` (double, for gradient checks)
#   THREADS - thread counts (DG_THREADS) to run the area at. The first count registers every
#             test case with ctest on its own ("area[tN]: name"); each further count runs the
#             whole executable once ("area[tN]: all"), since Catch's discovery runs once per target.
function(dg_test_area area lib)
  cmake_parse_arguments(ARG "" "" "THREADS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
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
    DG_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT ARG_THREADS)
    set(ARG_THREADS 2)
  endif()
  list(POP_FRONT ARG_THREADS first)
  catch_discover_tests(${exe}
    TEST_PREFIX "${area}[t${first}]: "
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
# dg-eval: the metrics (src/eval) and the learning run (apps/common/learning_eval).
dg_test_area(eval      dg_app_common   THREADS 2)
add_dependencies(test_eval dg-eval)

# WavLM at the real Large shapes (1.26 GB of random weights written by PyTorch, a minute on 2
# cores): its own test with label "large", so `ctest -LE large` leaves it out.
add_test(NAME "model[t2]: WavLM Large shapes" COMMAND test_model "[large]" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties("model[t2]: WavLM Large shapes" PROPERTIES LABELS large
                     ENVIRONMENT "DG_THREADS=2;OMP_WAIT_POLICY=PASSIVE")

# Layering: nothing includes a layer above its own.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/src
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
