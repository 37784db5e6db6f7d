// How one blocked product is split over the thread team: the float32 loop (gemm.cpp) and the
// bf16 loop (gemm_bf16.cpp) share it.
//
// Threads split the columns (panels) when there are at least two per thread, else the row
// tiles; each C element is then computed by one thread in a fixed order, so the result does not
// depend on the thread count. Inside a parallel region, or for a small product, it runs on the
// calling thread: a thread hand-off costs ~20 µs (PASSIVE), worth it from ~0.5 M multiply-adds,
// which also covers batch-1 matrix-vector products whose cost is streaming a large weight.
//
// Internal to src/tensor.
#pragma once
#include <omp.h>

#include <cstdint>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN
namespace gemm_split {

// fn(p0, p1, t0, t1): this thread's panels [p0, p1) and row tiles [t0, t1), never empty.
// rows_first: split the row tiles when there are at least 16 per thread, for a loop that converts
// its rows of A (the bf16 loop rounds each row once then, not once per thread).
template <class Fn>
void over_team(int64_t panels, int64_t tiles, double multiply_adds, Fn&& fn, bool rows_first = false) {
  const int nt = omp_in_parallel() || multiply_adds < 5e5 ? 1 : num_threads();
  const bool split_panels = rows_first && tiles >= 16 * nt ? false : panels >= 2 * nt;
  auto run = [&](int64_t id, int64_t k) {
    const int64_t p0 = split_panels ? panels * id / k : 0, p1 = split_panels ? panels * (id + 1) / k : panels;
    const int64_t t0 = split_panels ? 0 : tiles * id / k, t1 = split_panels ? tiles : tiles * (id + 1) / k;
    if (p0 < p1 && t0 < t1) fn(p0, p1, t0, t1);
  };
  if (nt <= 1) {
    run(0, 1);
    return;
  }
#pragma omp parallel num_threads(nt)
  run(omp_get_thread_num(), omp_get_num_threads());
}

}  // namespace gemm_split
DG_NAMESPACE_END
