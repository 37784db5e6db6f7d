# libFuzzer targets, one per parser (see fuzz/README.md). Built only with -DDG_FUZZ=ON and clang.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "DG_FUZZ: the fuzz targets need clang (CC=clang CXX=clang++ cmake ...); not built")
  return()
endif()

set(DG_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs in its ctest")
set(DG_FUZZ_TARGETS bvh npy wav word_timings yaml_config h5)
# Fixture files that seed each target's corpus (when ../shared/fixtures is present).
set(_glob_bvh "*.bvh")
set(_glob_npy "*.npy")
set(_glob_wav "*.wav")
set(_glob_word_timings "*.TextGrid")
set(_glob_yaml_config "*.yaml")
set(_glob_h5 "*.h5")
set(_len_h5 65536)
# libhdf5 1.10.8 itself loops forever on some corrupt files (H5HG_read on a damaged global
# heap, reading a string attribute): that hang is upstream's, so the bounded run records
# timeouts (timeout-* files) without failing; crashes and sanitizer reports still fail it.
set(_args_h5 "-fork=1 -ignore_timeouts=1")
set(_len_wav 16384)
get_filename_component(_fixtures ${CMAKE_SOURCE_DIR}/../shared/fixtures ABSOLUTE)

add_executable(dg-fuzz-seeds make_seeds.cpp)
target_link_libraries(dg-fuzz-seeds PRIVATE deepgesture)
add_test(NAME fuzz:seeds COMMAND dg-fuzz-seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set_tests_properties(fuzz:seeds PROPERTIES FIXTURES_SETUP dg_fuzz_seeds)

foreach(t ${DG_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE dg_app_common)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  if(DEFINED _len_${t})
    set(_len ${_len_${t}})
  else()
    set(_len 8192)
  endif()
  add_test(NAME fuzz:${t}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${t}> -DSEEDS=${CMAKE_CURRENT_BINARY_DIR}/seeds/${t}
                   -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/corpus/${t} -DSECONDS=${DG_FUZZ_SECONDS} -DMAX_LEN=${_len}
                   -DFIXTURES=${_fixtures} -DFIXTURE_GLOB=${_glob_${t}} "-DEXTRA=${_args_${t}}" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  math(EXPR _timeout "${DG_FUZZ_SECONDS} * 3 + 60")
  set_tests_properties(fuzz:${t} PROPERTIES FIXTURES_REQUIRED dg_fuzz_seeds TIMEOUT ${_timeout}
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1;DG_THREADS=1")
endforeach()
