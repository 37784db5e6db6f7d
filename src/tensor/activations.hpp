// Pointwise activations as forward/backward pairs over n contiguous values.
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// GELU, exact erf form: y = x · Φ(x) = 0.5 x (1 + erf(x / √2)).
void gelu_forward(const real* x, real* y, int64_t n);
// dx = dy · (Φ(x) + x φ(x)).
void gelu_backward(const real* x, const real* dy, real* dx, int64_t n);

// SiLU: y = x · σ(x);  dx = dy · σ(x) (1 + x (1 − σ(x))).
void silu_forward(const real* x, real* y, int64_t n);
void silu_backward(const real* x, const real* dy, real* dx, int64_t n);

DG_NAMESPACE_END
