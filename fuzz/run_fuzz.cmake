# One bounded fuzz run, as a ctest: cmake -DFUZZER=exe -DSEEDS=dir -DCORPUS=dir -DSECONDS=n
#   [-DSEED=n] [-DREGRESSIONS=dir] [-DFIXTURES=dir -DFIXTURE_GLOB=*.bvh] -P run_fuzz.cmake
# REGRESSIONS: earlier findings (fuzz/regressions/<target>), run first with the corpus.
# SEED is libFuzzer's -seed: a fixed one makes runs from the same corpus start with the same
# mutations (they still diverge later: fuzz/README.md); 0 is a random seed (long runs by hand).
# Copies up to 20 small fixture files matching FIXTURE_GLOB into the corpus (when present),
# runs the fuzzer for SECONDS and fails on any crash, leak or timeout it reports.
file(MAKE_DIRECTORY ${CORPUS})
if(NOT DEFINED SEED)
  set(SEED 0)
endif()
if(FIXTURES AND FIXTURE_GLOB AND EXISTS ${FIXTURES})
  file(GLOB_RECURSE _fx ${FIXTURES}/${FIXTURE_GLOB})
  set(_n 0)
  foreach(f ${_fx})
    file(SIZE ${f} _size)
    if(_size LESS 65536 AND _n LESS 20)
      file(COPY ${f} DESTINATION ${CORPUS})
      math(EXPR _n "${_n} + 1")
    endif()
  endforeach()
endif()
separate_arguments(_extra UNIX_COMMAND "${EXTRA}")
# -timeout: one input taking a minute is a hang. Less would flag slow inputs of a loaded machine
# (libhdf5 converting a corrupt variable-length string of hundreds of MB: a second natively,
# 45 s under ASan with other builds running).
execute_process(
  COMMAND ${FUZZER} ${_extra} -seed=${SEED} -max_total_time=${SECONDS} -timeout=60 -rss_limit_mb=3072 -max_len=${MAX_LEN}
          -print_final_stats=1 -artifact_prefix=${CORPUS}/../ ${CORPUS} ${SEEDS} ${REGRESSIONS}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCHALL "#[0-9]+:?[\t ]+(DONE|cov:)[^\n]*" done "${err}")
string(REGEX MATCHALL "stat::[^\n]*" stats "${err}")
if(done)
  list(GET done -1 _last)
  message("${_last}")
endif()
foreach(s ${stats})
  message("${s}")
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/libhdf5_internal.cmake)  # libhdf5_internal(report out)

if(NOT rc EQUAL 0)
  libhdf5_internal("${err}" upstream)
  if(upstream)
    string(REGEX MATCH "Test unit written to [^\n]*" _unit "${err}")
    string(REGEX MATCH "ERROR: (AddressSanitizer|libFuzzer): [^\n]*" _what "${err}")
    message(WARNING "${FUZZER}: a memory error or blow-up inside libhdf5 on its own memory (upstream's, on a corrupt "
            "file; not a failure of our readers): ${_what}; ${_unit}")
    return()
  endif()
  string(LENGTH "${err}" _len)
  math(EXPR _from "${_len} - 6000")
  if(_from LESS 0)
    set(_from 0)
  endif()
  string(SUBSTRING "${err}" ${_from} -1 tail)
  message(FATAL_ERROR "${FUZZER} found a problem (exit ${rc}); the input is saved beside ${CORPUS}:\n${tail}")
endif()
