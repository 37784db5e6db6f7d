# Fails when a source with hand-written vector code (intrinsics, target attributes) does not
# compile for a portable x86-64 build (-DDG_NATIVE=OFF: SSE2 is all the build's target has).
# Such code must carry its own target attributes for every instruction it uses; a native build
# (-march=native on an AVX-512 machine) would hide a missing one, as it once hid an AVX512DQ
# intrinsic in an AVX512F function. Inlining errors of that kind show only with optimisation on,
# so each file is compiled at -O2 (to /dev/null).
if(NOT PROCESSOR MATCHES "x86_64|AMD64")
  message(STATUS "not an x86-64 build: nothing to check")
  return()
endif()
file(GLOB_RECURSE sources ${SRC}/*.cpp)
set(checked 0)
set(errors "")
foreach(f ${sources})
  file(STRINGS ${f} hits REGEX "immintrin|DG_TARGET_|__attribute__\\(\\(target")
  if(NOT hits)
    continue()
  endif()
  math(EXPR checked "${checked} + 1")
  execute_process(COMMAND ${CXX} -std=c++20 -O2 -march=x86-64 -fopenmp -I${SRC} -isystem ${EIGEN} -c ${f}
                          -o /dev/null
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(APPEND errors "  ${f}:\n${err}\n")
  endif()
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "no source with vector code found under ${SRC}: the check checks nothing")
endif()
if(errors)
  message(FATAL_ERROR "these sources do not compile for a portable x86-64 build:\n${errors}")
endif()
message(STATUS "${checked} sources with vector code compile for portable x86-64")
