#include "tensor/threads.hpp"

#include <Eigen/Core>
#include <cstdlib>
#include <string>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {
int g_threads = 0;  // 0 = not yet decided
}

int default_num_threads() {
  if (const char* env = std::getenv("DG_THREADS"); env && *env) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    DG_CHECK(end && *end == '\0' && n >= 1 && n <= 1024, "DG_THREADS must be a positive integer, got '", env, "'");
    return static_cast<int>(n);
  }
  return omp_get_num_procs();
}

void set_num_threads(int n) {
  DG_CHECK(n >= 1, "thread count must be >= 1, got ", n);
  g_threads = n;
  omp_set_num_threads(n);
  Eigen::setNbThreads(n);
}

int num_threads() {
  if (g_threads == 0) set_num_threads(default_num_threads());
  return g_threads;
}

DG_NAMESPACE_END
