#include "tensor/losses.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tensor/lane_sum.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
// Sum of f(i) over [0, n) in fixed blocks, each over 8 lanes (tensor/lane_sum.hpp): identical at
// any thread count, and vectorised where f has no data-dependent branch (a branch on the data
// mispredicts half the time, and one running sum is a chain of dependent double additions).
template <class F>
double blocked_sum(int64_t n, F&& f) {
  constexpr int64_t kBlock = 4096;
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> part(blocks, 0.0);
  parallel_for(blocks, kBlock * 4, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock;
      part[b] = lane_sum_of(std::min(kBlock, n - s), [&f, s](int64_t i) { return f(s + i); });
    }
  });
  double s = 0;
  for (double v : part) s += v;
  return s;
}
}  // namespace

double smooth_l1_forward(const real* pred, const real* target, int64_t n, double beta) {
  const double half_over_beta = 0.5 / beta;
  // 0.5 q²/β + (d − q) with q = min(d, β): 0.5 d²/β below β, d − 0.5β above, without a branch.
  const double s = blocked_sum(n, [pred, target, beta, half_over_beta](int64_t i) {
    const double d = std::abs(static_cast<double>(pred[i]) - target[i]);
    const double q = std::min(d, beta);
    return q * q * half_over_beta + (d - q);
  });
  return s / static_cast<double>(n);
}

void smooth_l1_backward(const real* pred, const real* target, int64_t n, double beta, double scale, real* dpred) {
  const real k = static_cast<real>(scale / static_cast<double>(n));
  const real b = static_cast<real>(beta);
  parallel_for(n, 4, [&](int64_t s, int64_t e) {
    for (int64_t i = s; i < e; ++i) {
      const real d = pred[i] - target[i];
      dpred[i] = k * (d < -b ? real(-1) : d > b ? real(1) : d / b);
    }
  });
}

double mse_forward(const real* pred, const real* target, int64_t n) {
  return blocked_sum(n, [pred, target](int64_t i) {
           const double d = static_cast<double>(pred[i]) - target[i];
           return d * d;
         }) /
         static_cast<double>(n);
}

void mse_backward(const real* pred, const real* target, int64_t n, double scale, real* dpred) {
  const real k = static_cast<real>(2.0 * scale / static_cast<double>(n));
  parallel_for(n, 2, [&](int64_t s, int64_t e) {
    for (int64_t i = s; i < e; ++i) dpred[i] = k * (pred[i] - target[i]);
  });
}

DG_NAMESPACE_END
