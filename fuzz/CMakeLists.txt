# libFuzzer targets, one per parser (see fuzz/README.md). Built only with -DDG_FUZZ=ON and clang.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "DG_FUZZ: the fuzz targets need clang (CC=clang CXX=clang++ cmake ...); not built")
  return()
endif()

# The readers the targets exercise and what they call, and nothing else: this clang build takes
# a few minutes on 2 cores (the whole library would take most of an hour). A target that needs
# another file fails to link; add the file here.
set(DG_FUZZ_READER_SOURCES
  src/tensor/activations.cpp src/tensor/atomic_file.cpp src/tensor/block_cache.cpp src/tensor/cpu_isa.cpp src/tensor/dropout_mask.cpp src/tensor/gemm.cpp src/tensor/gemm_tile.cpp src/tensor/h5.cpp src/tensor/h5_checked_reader.cpp src/tensor/h5_object_header_check.cpp src/tensor/memory_limit.cpp
  src/tensor/bf16.cpp src/tensor/gemm_bf16.cpp src/tensor/npy.cpp src/tensor/rng.cpp src/tensor/packed_gemm.cpp src/tensor/shape.cpp src/tensor/storage.cpp src/tensor/tensor.cpp src/tensor/threads.cpp
  src/data/audio_io.cpp src/data/bvh.cpp src/data/csv_matrix.cpp src/data/dataset_file.cpp src/data/norm_stats.cpp src/data/rotation.cpp
  src/data/skeleton.cpp src/data/word_timings.cpp
  src/nn/checkpoint_config.cpp src/nn/config_json.cpp src/nn/denoiser_config.cpp
  apps/common/config.cpp)
list(TRANSFORM DG_FUZZ_READER_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/)
add_library(dg_fuzz_readers STATIC ${DG_FUZZ_READER_SOURCES})
dg_configure_library(dg_fuzz_readers)
target_include_directories(dg_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR}/apps/common)
target_link_libraries(dg_fuzz_readers PUBLIC yaml-cpp)

# Seconds per target; the ctest `fuzz` (tests/CMakeLists.txt) passes its own.
set(DG_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs in its ctest")
# libFuzzer's -seed for the ctest runs: fixed, so that runs of a commit start from the same
# mutations (fuzz/README.md); 0 draws one (scripts/fuzz.sh with DG_FUZZ_SEED=0).
set(DG_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the fuzz ctests (0: random)")
set(DG_FUZZ_TARGETS bvh npy wav word_timings yaml_config h5)
# The seed corpus: written by dg-fuzz-seeds of the test build (scripts/fuzz.sh passes its folder).
set(DG_FUZZ_SEEDS "" CACHE PATH "folder with the seed corpus (<target>/ inside), from dg-fuzz-seeds")
# Fixture files that seed each target's corpus (when ../shared/fixtures is present).
set(_glob_bvh "*.bvh")
set(_glob_npy "*.npy")
set(_glob_wav "*.wav")
set(_glob_word_timings "*.TextGrid")
set(_glob_yaml_config "*.yaml")
set(_glob_h5 "*.h5")
set(_len_h5 65536)
set(_len_wav 16384)
get_filename_component(_fixtures ${CMAKE_SOURCE_DIR}/../shared/fixtures ABSOLUTE)

foreach(t ${DG_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE dg_fuzz_readers)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  if(DEFINED _len_${t})
    set(_len ${_len_${t}})
  else()
    set(_len 8192)
  endif()
  set(_regressions "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    set(_regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  add_test(NAME fuzz:${t}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${t}> -DSEEDS=${DG_FUZZ_SEEDS}/${t}
                   -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/corpus/${t} -DSECONDS=${DG_FUZZ_SECONDS} -DSEED=${DG_FUZZ_SEED} -DREGRESSIONS=${_regressions} -DMAX_LEN=${_len}
                   -DFIXTURES=${_fixtures} -DFIXTURE_GLOB=${_glob_${t}} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  math(EXPR _timeout "${DG_FUZZ_SECONDS} * 3 + 60")
  set(_asan detect_leaks=1)
  if(t STREQUAL "h5")
    # libhdf5 (C, not instrumented) mallocs sizes it decodes from the file before checking them
    # against the file's end (1.10.8: an object header continuation's length, in H5Fopen). A
    # normal malloc returns NULL for an absurd size and libhdf5 fails the call, which our reader
    # reports naming the file; ASan would abort instead. Let malloc fail as it does outside
    # ASan. C++ allocations (ours: operator new) are still reported by ASan, and ours through
    # aligned_alloc throw std::bad_alloc, which the target does not catch.
    string(APPEND _asan ":allocator_may_return_null=1")
  endif()
  set_tests_properties(fuzz:${t} PROPERTIES TIMEOUT ${_timeout}
                       ENVIRONMENT "ASAN_OPTIONS=${_asan};LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;UBSAN_OPTIONS=print_stacktrace=1;DG_THREADS=1")
endforeach()
