#include "tensor/reduce.hpp"

#include <vector>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

Tensor sum_axis(const Tensor& x, int axis, bool keepdim) {
  const int ax = x.shape().normalize_axis(axis);
  std::vector<int64_t> dims = x.shape().dims();
  int64_t outer = 1, inner = 1;
  for (int i = 0; i < ax; ++i) outer *= dims[i];
  for (int i = ax + 1; i < x.ndim(); ++i) inner *= dims[i];
  const int64_t n = dims[ax];
  if (keepdim) dims[ax] = 1;
  else dims.erase(dims.begin() + ax);
  Tensor out = Tensor::empty(Shape(dims), x.name() + ".sum");
  const real* px = x.data();
  real* po = out.data();
  parallel_for(outer, n * inner, [&](int64_t o0, int64_t o1) {
    std::vector<double> acc(inner);
    for (int64_t o = o0; o < o1; ++o) {
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int64_t k = 0; k < n; ++k) {
        const real* row = px + (o * n + k) * inner;
        for (int64_t i = 0; i < inner; ++i) acc[i] += row[i];
      }
      for (int64_t i = 0; i < inner; ++i) po[o * inner + i] = static_cast<real>(acc[i]);
    }
  });
  return out;
}

double sum_all(const Tensor& x) {
  // Fixed-size blocks summed in order: the same result at any thread count.
  constexpr int64_t kBlock = 4096;
  const int64_t n = x.numel(), blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> part(blocks, 0.0);
  const real* p = x.data();
  parallel_for(blocks, kBlock, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      double acc = 0;
      const int64_t e = std::min(n, (b + 1) * kBlock);
      for (int64_t i = b * kBlock; i < e; ++i) acc += p[i];
      part[b] = acc;
    }
  });
  double total = 0;
  for (double v : part) total += v;
  return total;
}

void column_sums(const real* x, int64_t rows, int64_t n, real* out) {
  parallel_for(n, rows, [&](int64_t j0, int64_t j1) {
    std::vector<double> acc(static_cast<size_t>(j1 - j0), 0.0);  // (j1 − j0,)
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t j = j0; j < j1; ++j) acc[j - j0] += x[r * n + j];
    for (int64_t j = j0; j < j1; ++j) out[j] = static_cast<real>(acc[j - j0]);
  });
}

DG_NAMESPACE_END
