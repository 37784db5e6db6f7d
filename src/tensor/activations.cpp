#include "tensor/activations.hpp"

#include <cmath>
#include <unsupported/Eigen/SpecialFunctions>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
}  // namespace

void gelu_forward(const real* x, real* y, int64_t n) {
  using Arr = Eigen::Array<real, Eigen::Dynamic, 1>;
  parallel_for(n, 16, [&](int64_t b, int64_t e) {
    const Eigen::Map<const Arr> in(x + b, e - b);
    Eigen::Map<Arr> out(y + b, e - b);
    // Eigen's erf is vectorised for float (and exact std::erf for double), as in fused.cpp.
    out = real(0.5) * in * (real(1) + (in * real(kInvSqrt2)).erf());
  });
}

void gelu_backward(const real* x, const real* dy, real* dx, int64_t n) {
  parallel_for(n, 24, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const real cdf = real(0.5) * (real(1) + std::erf(x[i] * real(kInvSqrt2)));
      const real pdf = real(kInvSqrt2Pi) * std::exp(real(-0.5) * x[i] * x[i]);
      dx[i] = dy[i] * (cdf + x[i] * pdf);
    }
  });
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
