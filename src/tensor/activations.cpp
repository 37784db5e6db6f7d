#include "tensor/activations.hpp"

#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/SpecialFunctions>
#include <vector>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
constexpr int64_t kBlock = 1024;  // elements per vectorised block (stays in L1)
using Arr = Eigen::Array<real, Eigen::Dynamic, 1>;
using CArrMap = Eigen::Map<const Arr>;
using ArrMap = Eigen::Map<Arr>;

// y = GELU(x) over len values: the one expression gelu_forward and gelu_rows_inplace share.
// Eigen evaluates the same polynomial for its vector lanes and its scalar head and tail
// elements, so an element's value does not depend on where its segment starts.
inline void gelu_segment(const real* x, real* y, int64_t len) {
  CArrMap in(x, len);
  ArrMap out(y, len);
  out = real(0.5) * in * (real(1) + (in * real(kInvSqrt2)).erf());
}
}  // namespace

void gelu_forward(const real* x, real* y, int64_t n, const DropoutMask& mask) {
  parallel_for((n + kBlock - 1) / kBlock, 40 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> m(mask.active ? kBlock : 0);  // (block,) mask values
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      gelu_segment(x + s, y + s, len);
      if (mask.active) {
        mask.fill(s, len, m.data());
        ArrMap(y + s, len) *= CArrMap(m.data(), len);
      }
    }
  });
}

void gelu_rows_inplace(real* x, int64_t ld, int64_t rows, int64_t cols) {
  for (int64_t r = 0; r < rows; ++r) gelu_segment(x + r * ld, x + r * ld, cols);
}

void gelu_backward(const real* x, const real* dy, real* dx, int64_t n, const DropoutMask& mask) {
  parallel_for((n + kBlock - 1) / kBlock, 60 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> m(mask.active ? kBlock : 0);
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      CArrMap in(x + s, len), g(dy + s, len);
      ArrMap out(dx + s, len);
      // GELU'(x) = Φ(x) + x φ(x)
      out = g * (real(0.5) * (real(1) + (in * real(kInvSqrt2)).erf()) +
                 in * real(kInvSqrt2Pi) * (real(-0.5) * in * in).exp());
      if (mask.active) {
        mask.fill(s, len, m.data());
        out *= CArrMap(m.data(), len);
      }
    }
  });
}

void gelu_forward_ref(const real* x, real* y, int64_t n, const DropoutMask& mask) {
  for (int64_t i = 0; i < n; ++i) {
    const double v = x[i];
    const double g = 0.5 * v * (1 + std::erf(v * kInvSqrt2));
    y[i] = static_cast<real>(mask.keep(i) ? g * mask.scale : 0.0);
  }
}

void silu_forward(const real* x, real* y, int64_t n) {
  parallel_for(n, 12, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) y[i] = x[i] / (real(1) + std::exp(-x[i]));
  });
}

void silu_backward(const real* x, const real* dy, real* dx, int64_t n) {
  parallel_for(n, 12, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const real s = real(1) / (real(1) + std::exp(-x[i]));
      dx[i] = dy[i] * s * (real(1) + x[i] * (real(1) - s));
    }
  });
}

DG_NAMESPACE_END
