// Elapsed wall time and the process's CPU time: progress lines, run reports and benchmarks.
#pragma once
#include <chrono>
#include <ctime>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Seconds of steady (monotonic) wall time since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU seconds this process has used, all threads together: less distorted by other load on
// the machine than wall time.
inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

DG_NAMESPACE_END
