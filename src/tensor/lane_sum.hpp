// Σ f(x[i]) in double over 8 interleaved partial sums, added in a fixed order at the end.
//
// One serial chain of double additions waits on each add (4 cycles), which made it most of a
// LayerNorm or softmax row's time at 219–1024 values; 8 independent lanes vectorise. The order
// is not the sequential one, so the last bits of a sum can differ from it, but it is the same
// for any thread count (a row is summed by one thread).
//
// Internal to src/tensor (layernorm.cpp, softmax.cpp, losses.cpp).
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Σ term(i) for i in [0, n); term must be free of data-dependent branches to vectorise.
template <class F>
double lane_sum_of(int64_t n, F term) {
  constexpr int kLanes = 8;
  double part[kLanes] = {};
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int l = 0; l < kLanes; ++l) part[l] += term(i + l);
  double sum = 0;
  for (; i < n; ++i) sum += term(i);
  for (int l = 0; l < kLanes; ++l) sum += part[l];
  return sum;
}

template <class F>
double lane_sum(const real* x, int64_t n, F f) {
  return lane_sum_of(n, [x, &f](int64_t i) { return f(static_cast<double>(x[i])); });
}

inline double lane_sum(const real* x, int64_t n) {
  return lane_sum(x, n, [](double v) { return v; });
}

DG_NAMESPACE_END
