#include "tensor/activations.hpp"

#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/SpecialFunctions>
#include <vector>

#include "tensor/bf16.hpp"
#include "tensor/gemm_bf16.hpp"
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

namespace {
// dx = dy ⊙ GELU'(x) over len values, GELU'(x) = Φ(x) + x φ(x); dx may be dy.
inline void gelu_backward_segment(const real* x, const real* dy, real* dx, int64_t len) {
  CArrMap in(x, len), g(dy, len);
  ArrMap out(dx, len);
  out = g * (real(0.5) * (real(1) + (in * real(kInvSqrt2)).erf()) + in * real(kInvSqrt2Pi) * (real(-0.5) * in * in).exp());
}
}  // namespace

void gelu_backward(const real* x, const real* dy, real* dx, int64_t n, const DropoutMask& mask) {
  parallel_for((n + kBlock - 1) / kBlock, 60 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> m(mask.active ? kBlock : 0);
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      gelu_backward_segment(x + s, dy + s, dx + s, len);
      if (mask.active) {
        mask.fill(s, len, m.data());
        ArrMap(dx + s, len) *= CArrMap(m.data(), len);
      }
    }
  });
}

namespace {
// act row r (cols,) at act + r·ld = bf16(mask ⊙ GELU(h)) for the rows [r0, r0 + rows) whose
// float32 values h (rows · cols,) are given in `h` (overwritten), the pad [cols, ld) zero.
void gelu_rows_to_bf16(real* h, int64_t r0, int64_t rows, int64_t cols, int64_t ld, const DropoutMask& mask,
                       real* m, uint16_t* act) {
  const int64_t len = rows * cols;
  gelu_segment(h, h, len);
  if (mask.active) {
    mask.fill(r0 * cols, len, m);
    ArrMap(h, len) *= CArrMap(m, len);
  }
  for (int64_t r = 0; r < rows; ++r) {
    uint16_t* row = act + (r0 + r) * ld;
    gemm_bf16_kernel::to_bf16(h + r * cols, row, cols);
    std::fill(row + cols, row + ld, uint16_t(0));
  }
}

// The rows of one block: about kBlock values, at least one row.
int64_t rows_per_block(int64_t cols) { return std::max<int64_t>(1, kBlock / std::max<int64_t>(cols, 1)); }

template <class Fn>  // fn(r0, rows, buffer (rows · cols,), mask buffer) over blocks of rows on the team
void over_row_blocks(int64_t rows, int64_t cols, double cost_per_value, const DropoutMask& mask, Fn&& fn) {
  const int64_t per = rows_per_block(cols), blocks = (rows + per - 1) / per;
  parallel_for(blocks, cost_per_value * per * cols, [&](int64_t b0, int64_t b1) {
    std::vector<real> buffer(static_cast<size_t>(per * cols)), m(mask.active ? per * cols : 0);  // (per · cols,)
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t r0 = b * per;
      fn(r0, std::min(per, rows - r0), buffer.data(), m.data());
    }
  });
}
}  // namespace

void round_gelu_bf16(const real* h, uint16_t* h_bits, uint16_t* act, int64_t rows, int64_t cols, int64_t ld,
                     const DropoutMask& mask) {
  over_row_blocks(rows, cols, 50, mask, [&](int64_t r0, int64_t n, real* buffer, real* m) {
    const int64_t s = r0 * cols, len = n * cols;
    gemm_bf16_kernel::to_bf16(h + s, h_bits + s, len);
    for (int64_t i = 0; i < len; ++i) buffer[i] = bf16_value(h_bits[s + i]);
    gelu_rows_to_bf16(buffer, r0, n, cols, ld, mask, m, act);
  });
}

void gelu_bf16(const uint16_t* h_bits, uint16_t* act, int64_t rows, int64_t cols, int64_t ld,
               const DropoutMask& mask) {
  over_row_blocks(rows, cols, 45, mask, [&](int64_t r0, int64_t n, real* buffer, real* m) {
    const int64_t s = r0 * cols, len = n * cols;
    for (int64_t i = 0; i < len; ++i) buffer[i] = bf16_value(h_bits[s + i]);
    gelu_rows_to_bf16(buffer, r0, n, cols, ld, mask, m, act);
  });
}

void gelu_backward_bf16(const uint16_t* h_bits, const real* dy, real* dx, int64_t n, const DropoutMask& mask) {
  parallel_for((n + kBlock - 1) / kBlock, 60 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> x(kBlock), m(mask.active ? kBlock : 0);  // (block,) h's values, mask values
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      for (int64_t i = 0; i < len; ++i) x[i] = bf16_value(h_bits[s + i]);
      gelu_backward_segment(x.data(), dy + s, dx + s, len);
      if (mask.active) {
        mask.fill(s, len, m.data());
        ArrMap(dx + s, len) *= CArrMap(m.data(), len);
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
