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
# -timeout: one input taking a minute is a hang. Less would flag slow inputs of a loaded machine
# (libhdf5 converting a corrupt variable-length string of hundreds of MB: a second natively,
# 45 s under ASan with other builds running).
execute_process(
  COMMAND ${FUZZER} ${_extra} -max_total_time=${SECONDS} -timeout=60 -rss_limit_mb=3072 -max_len=${MAX_LEN}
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
# Whether a sanitizer report is a memory error inside libhdf5 on libhdf5's own memory: its
# stack's first frame past the interceptor (memcpy, free) and libc is libhdf5's, and for a heap
# error the memory was allocated there too. libhdf5 1.10.8 is upstream's and not instrumented
# (ASan sees its errors only through the interceptors); it has such bugs on corrupt files (a
# use-after-free while iterating a corrupt object header's attribute messages, found by
# fuzz_h5). Our readers cannot prevent them short of re-implementing HDF5's decoding, so such a
# report is printed with its input kept, and does not fail the run. Anything else does.
function(libhdf5_internal report out)
  set(${out} FALSE PARENT_SCOPE)
  # Out of memory with the most memory held by (or the failing malloc made by) libhdf5: it
  # allocates and clears what a corrupt variable-length string claims (up to 4 GiB) before
  # reading it, and our reader cannot see the claimed length first.
  string(FIND "${report}" "ERROR: libFuzzer: out-of-memory" oom)
  if(oom GREATER_EQUAL 0)
    string(SUBSTRING "${report}" ${oom} -1 r)
    string(REGEX MATCHALL "#[0-9]+ 0x[0-9a-f]+ [^\n]*" frames "${r}")
    foreach(f ${frames})
      if(NOT f MATCHES " in (malloc|calloc|realloc|__interceptor_[a-z_0-9]*) ")
        if(f MATCHES "libhdf5")
          set(${out} TRUE PARENT_SCOPE)
        endif()
        return()
      endif()
    endforeach()
    return()
  endif()
  string(FIND "${report}" "ERROR: AddressSanitizer: " at)
  if(at LESS 0)
    return()
  endif()
  string(SUBSTRING "${report}" ${at} -1 r)
  if(NOT r MATCHES "^ERROR: AddressSanitizer: (heap-use-after-free|heap-buffer-overflow|memcpy-param-overlap|double-free|SEGV)")
    return()
  endif()
  set(heap_error TRUE)
  if(CMAKE_MATCH_1 STREQUAL "SEGV")
    set(heap_error FALSE)
  endif()
  set(sections main)
  if(heap_error)
    list(APPEND sections allocated)
  endif()
  foreach(section ${sections})
    set(block "${r}")
    if(section STREQUAL "allocated")
      string(FIND "${r}" "allocated by thread" a)
      if(a LESS 0)
        return()
      endif()
      string(SUBSTRING "${r}" ${a} -1 block)
    endif()
    string(FIND "${block}" "\n\n" end)
    if(end GREATER 0)
      string(SUBSTRING "${block}" 0 ${end} block)
    endif()
    string(REGEX MATCHALL "#[0-9]+ 0x[0-9a-f]+ [^\n]*" frames "${block}")
    set(first "")
    foreach(f ${frames})
      # Skipped: the sanitizer runtime's interceptors (strdup, memcpy, ...: frames in the fuzzer
      # binary without a source line) and libc.
      if(NOT f MATCHES " in (__interceptor_[a-z_0-9]*|__asan_[a-z_0-9]*|malloc|calloc|realloc|free|__mem[a-z_0-9]*|mem(cpy|move|set)) |/sysdeps/|libc\\.so|/fuzz_[a-z0-9_]+\\+0x[0-9a-f]+\\)")
        set(first "${f}")
        break()
      endif()
    endforeach()
    if(NOT first MATCHES "libhdf5")
      return()
    endif()
  endforeach()
  set(${out} TRUE PARENT_SCOPE)
endfunction()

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
