# One bounded fuzz run, as a ctest: cmake -DFUZZER=exe -DSEEDS=dir -DCORPUS=dir -DSECONDS=n
#   [-DFIXTURES=dir -DFIXTURE_GLOB=*.bvh] -P run_fuzz.cmake
# Copies up to 20 small fixture files matching FIXTURE_GLOB into the corpus (when present),
# runs the fuzzer for SECONDS and fails on any crash, leak or timeout it reports.
file(MAKE_DIRECTORY ${CORPUS})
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
execute_process(
  COMMAND ${FUZZER} ${_extra} -max_total_time=${SECONDS} -timeout=20 -rss_limit_mb=3072 -max_len=${MAX_LEN}
          -print_final_stats=1 -artifact_prefix=${CORPUS}/../ ${CORPUS} ${SEEDS}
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
if(NOT rc EQUAL 0)
  string(LENGTH "${err}" _len)
  math(EXPR _from "${_len} - 6000")
  if(_from LESS 0)
    set(_from 0)
  endif()
  string(SUBSTRING "${err}" ${_from} -1 tail)
  message(FATAL_ERROR "${FUZZER} found a problem (exit ${rc}); the input is saved beside ${CORPUS}:\n${tail}")
endif()
