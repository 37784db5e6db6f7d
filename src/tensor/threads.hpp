// One thread team for the whole program.
//
// OpenMP provides the team; Eigen's GEMM uses the same OpenMP runtime (it checks
// omp_in_parallel and runs single-threaded inside our parallel regions, so nothing nests).
// The count comes from set_num_threads(), or else DG_THREADS, or else the number of cores.
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

void set_num_threads(int n);
int num_threads();
// Reads DG_THREADS once; called by the first num_threads().
int default_num_threads();

// Runs fn(begin, end) over [0, n) split into contiguous chunks, one per thread, when the work
// is large enough (n * cost_per_item >= ~32k units) and we are not already inside a team.
template <class Fn>
void parallel_for(int64_t n, int64_t cost_per_item, Fn&& fn);

DG_NAMESPACE_END

#include "tensor/threads_impl.hpp"
