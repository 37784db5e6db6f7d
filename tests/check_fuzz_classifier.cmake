# The fuzz classifier (fuzz/libhdf5_internal.cmake) on out-of-memory reports in libFuzzer's real
# layout (clang 14, Debian 12): libFuzzer's and ASan's frames first, then the allocating one.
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
message(STATUS "fuzz classifier: libhdf5's allocation upstream, ours not")
