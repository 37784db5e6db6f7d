#include "tensor/fused.hpp"

#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/SpecialFunctions>
#include <vector>

#include "tensor/layernorm.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
using Arr = Eigen::Array<real, Eigen::Dynamic, 1>;
using CArrMap = Eigen::Map<const Arr>;
using ArrMap = Eigen::Map<Arr>;
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
constexpr int64_t kBlock = 1024;  // elements per vectorised block (stays in L1)
}  // namespace

void gelu_dropout_forward(const real* h, const DropoutMask& mask, real* y, int64_t n) {
  parallel_for((n + kBlock - 1) / kBlock, 40 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> m(kBlock);  // (block,) mask values
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      CArrMap x(h + s, len);
      ArrMap out(y + s, len);
      // Eigen's erf is vectorised for float (and exact std::erf for double).
      out = real(0.5) * x * (real(1) + (x * real(kInvSqrt2)).erf());
      if (mask.active) {
        mask.fill(s, len, m.data());
        out *= CArrMap(m.data(), len);
      }
    }
  });
}

void gelu_dropout_backward(const real* h, const DropoutMask& mask, const real* dy, real* dh, int64_t n) {
  parallel_for((n + kBlock - 1) / kBlock, 60 * kBlock, [&](int64_t b0, int64_t b1) {
    std::vector<real> m(kBlock);
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t s = b * kBlock, len = std::min(kBlock, n - s);
      CArrMap x(h + s, len), g(dy + s, len);
      ArrMap out(dh + s, len);
      // GELU'(x) = Φ(x) + x φ(x)
      out = g * (real(0.5) * (real(1) + (x * real(kInvSqrt2)).erf()) +
                 x * real(kInvSqrt2Pi) * (real(-0.5) * x * x).exp());
      if (mask.active) {
        mask.fill(s, len, m.data());
        out *= CArrMap(m.data(), len);
      }
    }
  });
}

void gelu_dropout_forward_ref(const real* h, const DropoutMask& mask, real* y, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    const double x = h[i];
    const double g = 0.5 * x * (1 + std::erf(x * kInvSqrt2));
    y[i] = static_cast<real>(mask.keep(i) ? g * mask.scale : 0.0);
  }
}

void add_dropout_layernorm_forward(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                   const real* bias, real* sum, real* y, real* mean, real* rstd, int64_t rows,
                                   int64_t C, double eps) {
  parallel_for(rows, 2 * C, [&](int64_t r0, int64_t r1) {
    std::vector<real> m(C);  // (C,) one row's mask
    for (int64_t r = r0; r < r1; ++r) {
      const real* xr = x + r * C;
      const real* ar = a + r * C;
      real* sr = sum + r * C;
      if (mask.active) {
        mask.fill(r * C, C, m.data());
        for (int64_t c = 0; c < C; ++c) sr[c] = xr[c] + ar[c] * m[c];
      } else {
        for (int64_t c = 0; c < C; ++c) sr[c] = xr[c] + ar[c];
      }
    }
  });
  layernorm_forward(sum, weight, bias, y, mean, rstd, rows, C, eps);
}

void add_dropout_layernorm_backward(const real* sum, const DropoutMask& mask, const real* weight, const real* mean,
                                    const real* rstd, const real* dy, real* dsum, real* da, real* dweight,
                                    real* dbias, int64_t rows, int64_t C) {
  layernorm_backward(sum, weight, mean, rstd, dy, dsum, dweight, dbias, rows, C);
  if (!da) return;
  parallel_for(rows, 2 * C, [&](int64_t r0, int64_t r1) {
    std::vector<real> m(C);
    for (int64_t r = r0; r < r1; ++r) {
      mask.fill(r * C, C, m.data());
      for (int64_t c = 0; c < C; ++c) da[r * C + c] = dsum[r * C + c] * m[c];
    }
  });
}

void add_dropout_layernorm_forward_ref(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                       const real* bias, real* y, int64_t rows, int64_t C, double eps) {
  std::vector<real> s(rows * C);  // (rows, C)
  for (int64_t i = 0; i < rows * C; ++i) s[i] = x[i] + a[i] * (mask.keep(i) ? mask.scale : real(0));
  layernorm_forward_ref(s.data(), weight, bias, y, rows, C, eps);
}

DG_NAMESPACE_END
