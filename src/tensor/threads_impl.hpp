#pragma once
#include <omp.h>

#include <algorithm>

DG_NAMESPACE_BEGIN

template <class Fn>
void parallel_for(int64_t n, int64_t cost_per_item, Fn&& fn) {
  if (n <= 0) return;
  const int nt = num_threads();
  if (nt <= 1 || omp_in_parallel() || n * cost_per_item < 32768 || n < 2) {
    fn(int64_t{0}, n);
    return;
  }
  const int teams = static_cast<int>(std::min<int64_t>(nt, n));
#pragma omp parallel num_threads(teams)
  {
    const int64_t id = omp_get_thread_num(), k = omp_get_num_threads();
    const int64_t begin = n * id / k, end = n * (id + 1) / k;
    if (begin < end) fn(begin, end);
  }
}

DG_NAMESPACE_END
