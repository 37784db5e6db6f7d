#include "tensor/softmax.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tensor/lane_sum.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
void softmax_row(const real* x, const real* m, real* y, int64_t cols) {
  if (cols <= 0) return;
  if (m) {
    for (int64_t j = 0; j < cols; ++j) y[j] = x[j] + m[j];
  } else if (y != x) {
    std::copy(x, x + cols, y);
  }
  // Eigen's max and exp are vectorised (the max is exact in any order; exp is a few ulp from
  // std::exp). A scalar max loop kept the running maximum in memory: 3/4 of the time here.
  Eigen::Map<Eigen::Array<real, Eigen::Dynamic, 1>> e(y, cols);
  const real mx = e.maxCoeff();
  // Below −104 exp(x) is below the smallest denormal: exactly 0, as a −FLT_MAX mask needs. Said
  // here because Eigen's exp clamps its input to about −88 in an SSE2 (portable) build, which
  // would give masked keys a weight of ~1e-38 there; AVX-512's exp already gives 0.
  e = e - mx;
  e = (e > real(-104)).select(e.exp(), real(0));
  // The sum in double over 8 lanes (tensor/lane_sum.hpp: vectorised, where one serial chain of
  // double additions took as long as the exp), in a fixed order whatever the threads.
  const double sum = lane_sum(y, cols);
  const real inv = static_cast<real>(1.0 / sum);
  for (int64_t i = 0; i < cols; ++i) y[i] *= inv;
}
}  // namespace

void softmax_forward(const real* x, const real* mask, int64_t mask_rows, real* y, int64_t rows, int64_t cols) {
  parallel_for(rows, 8 * cols, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r)
      softmax_row(x + r * cols, mask ? mask + (r % mask_rows) * cols : nullptr, y + r * cols, cols);
  });
}

void softmax_backward(const real* y, const real* dy, real* dx, int64_t rows, int64_t cols) {
  parallel_for(rows, 4 * cols, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const real* yr = y + r * cols;
      const real* gr = dy + r * cols;
      double dot = 0;
      for (int64_t j = 0; j < cols; ++j) dot += static_cast<double>(yr[j]) * gr[j];
      const real d = static_cast<real>(dot);
      for (int64_t j = 0; j < cols; ++j) dx[r * cols + j] = yr[j] * (gr[j] - d);
    }
  });
}

void softmax_forward_ref(const real* x, const real* mask, int64_t mask_rows, real* y, int64_t rows, int64_t cols) {
  for (int64_t r = 0; r < rows; ++r) {
    const real* m = mask ? mask + (r % mask_rows) * cols : nullptr;
    double mx = -std::numeric_limits<double>::infinity();
    for (int64_t j = 0; j < cols; ++j) mx = std::max(mx, double(x[r * cols + j]) + (m ? m[j] : 0.0));
    double sum = 0;
    for (int64_t j = 0; j < cols; ++j) sum += std::exp(double(x[r * cols + j]) + (m ? m[j] : 0.0) - mx);
    for (int64_t j = 0; j < cols; ++j)
      y[r * cols + j] = static_cast<real>(std::exp(double(x[r * cols + j]) + (m ? m[j] : 0.0) - mx) / sum);
  }
}

DG_NAMESPACE_END
