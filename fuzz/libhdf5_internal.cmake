# The classifier of fuzz reports that run_fuzz.cmake uses; tests/check_fuzz_classifier.cmake
# runs it on reports in libFuzzer's real layout.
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
      # libFuzzer's and ASan's own frames come first (the malloc hook that reports the limit).
      if(NOT f MATCHES " in (malloc|calloc|realloc|__interceptor_[a-z_0-9]*|__sanitizer[A-Za-z_0-9:]*|__asan[A-Za-z_0-9:]*|fuzzer::[A-Za-z_0-9:]*)[ (]")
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
  if(NOT r MATCHES "^ERROR: AddressSanitizer: (heap-use-after-free|heap-buffer-overflow|memcpy-param-overlap|double-free|SEGV|unknown-crash)")
    return()
  endif()
  set(heap_error TRUE)
  # A SEGV, and a read through a wild pointer (ASan: "unknown-crash", or "is a wild pointer"
  # with no allocation to name), have no allocating stack: the faulting stack alone decides.
  if(CMAKE_MATCH_1 MATCHES "^(SEGV|unknown-crash)$" OR r MATCHES "is a wild pointer")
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
