# The fuzz classifier (fuzz/libhdf5_internal.cmake) on reports in libFuzzer's real layout (clang
# 14, Debian 12). Out of memory: libFuzzer's and ASan's frames first, then the allocating one.
# An allocation libhdf5 makes is upstream's; the same report with the allocation in our code
# fails the run.
include(${CMAKE_CURRENT_LIST_DIR}/../fuzz/libhdf5_internal.cmake)
set(head "==5295== ERROR: libFuzzer: out-of-memory (malloc(3221229576))
   To change the out-of-memory limit use -rss_limit_mb=<N>

    #0 0x55f00395d881 in __sanitizer_print_stack_trace (/b/fuzz/fuzz_h5+0x1ba881) (BuildId: f217)
    #1 0x55f0038d01d8 in fuzzer::PrintStackTrace() (/b/fuzz/fuzz_h5+0x12d1d8) (BuildId: f217)
    #2 0x55f0038b4ce5 in fuzzer::Fuzzer::HandleMalloc(unsigned long) (/b/fuzz/fuzz_h5+0x111ce5) (BuildId: f217)
    #3 0x55f0038b4bfa in fuzzer::MallocHook(void const volatile*, unsigned long) (/b/fuzz/fuzz_h5+0x111bfa) (BuildId: f217)
    #4 0x55f003964d07 in __sanitizer::RunMallocHooks(void const*, unsigned long) (/b/fuzz/fuzz_h5+0x1c1d07) (BuildId: f217)
    #5 0x55f0038d3404 in __asan::Allocator::Allocate(unsigned long, unsigned long, __sanitizer::BufferedStackTrace*, __asan::AllocType, bool) (/b/fuzz/fuzz_h5+0x130404) (BuildId: f217)
    #6 0x55f0038d2d43 in __asan::asan_malloc(unsigned long, __sanitizer::BufferedStackTrace*) (/b/fuzz/fuzz_h5+0x12fd43) (BuildId: f217)
    #7 0x55f0039537fd in malloc (/b/fuzz/fuzz_h5+0x1b07fd) (BuildId: f217)
")
set(upstream "${head}    #8 0x7f3edcb233e4  (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x1233e4) (BuildId: e923)
    #9 0x7f3edcb23af1 in H5FL_blk_malloc (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x123af1) (BuildId: e923)
    #10 0x7f3edcc4ddac in H5T__conv_vlen (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x24ddac) (BuildId: e923)
    #16 0x55f0039b4cca in dg::f32::H5File::read_strings(std::string const&) const /src/tensor/h5.cpp:373:5
SUMMARY: libFuzzer: out-of-memory
")
set(ours "${head}    #8 0x55f0039b4cca in dg::f32::H5File::read_strings(std::string const&) const /src/tensor/h5.cpp:373:5
    #9 0x7f3edcc4157f in H5T_convert (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x24157f) (BuildId: e923)
SUMMARY: libFuzzer: out-of-memory
")
libhdf5_internal("${upstream}" a)
libhdf5_internal("${ours}" b)
if(NOT a)
  message(FATAL_ERROR "an out-of-memory in libhdf5's own allocation was not classified as upstream")
endif()
if(b)
  message(FATAL_ERROR "an out-of-memory in our own allocation was classified as upstream")
endif()

# A read through a wild pointer (no allocation to name; clang 14's layout): libhdf5's memcpy
# from its own decoding is upstream's; the same read from our code is not.
set(wild_head "==7675==ERROR: AddressSanitizer: heap-buffer-overflow on address 0x611000008658 at pc 0x559b76efbbe4 bp 0x7fffe3d93d90 sp 0x7fffe3d93558
READ of size 16 at 0x611000008658 thread T0
    #0 0x559b76efbbe3 in __interceptor_memcpy (/b/fuzz/fuzz_h5+0x172be3) (BuildId: a62d)
")
set(wild_tail "
Address 0x611000008658 is a wild pointer inside of access range of size 0x000000000010.
SUMMARY: AddressSanitizer: heap-buffer-overflow (/b/fuzz/fuzz_h5+0x172be3) (BuildId: a62d) in __interceptor_memcpy
")
set(wild_upstream "${wild_head}    #1 0x7f80d0990f18  (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x190f18) (BuildId: e923)
    #2 0x7f80d09b4ca4 in H5O__msg_iterate_real (/lib/x86_64-linux-gnu/libhdf5_serial.so.103+0x1b4ca4) (BuildId: e923)
    #3 0x559b76fccaa6 in dg::f32::H5File::has_attr(std::string const&, std::string const&) const /src/tensor/h5.cpp:434:22
${wild_tail}")
set(wild_ours "${wild_head}    #1 0x559b76fccaa6 in dg::f32::H5File::has_attr(std::string const&, std::string const&) const /src/tensor/h5.cpp:434:22
${wild_tail}")
string(REPLACE "heap-buffer-overflow on" "unknown-crash on" unknown_upstream "${wild_upstream}")
libhdf5_internal("${wild_upstream}" c)
libhdf5_internal("${wild_ours}" d)
libhdf5_internal("${unknown_upstream}" e)
if(NOT c OR NOT e)
  message(FATAL_ERROR "a wild read by libhdf5's own decoding was not classified as upstream")
endif()
if(d)
  message(FATAL_ERROR "a wild read in our code was classified as upstream")
endif()
message(STATUS "fuzz classifier: libhdf5's allocation and wild reads upstream, ours not")
