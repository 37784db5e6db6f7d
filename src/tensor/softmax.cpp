#include "tensor/softmax.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
void softmax_row(const real* x, const real* m, real* y, int64_t cols) {
  real mx = -std::numeric_limits<real>::max();
  for (int64_t j = 0; j < cols; ++j) {
    y[j] = m ? x[j] + m[j] : x[j];
    mx = std::max(mx, y[j]);
  }
  // Eigen's exp is vectorised (a few ulp from std::exp); the sum stays in double.
  Eigen::Map<Eigen::Array<real, Eigen::Dynamic, 1>> e(y, cols);
  e = (e - mx).exp();
  const double sum = e.template cast<double>().sum();
  const real inv = static_cast<real>(1.0 / sum);
  for (int64_t j = 0; j < cols; ++j) y[j] *= inv;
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
