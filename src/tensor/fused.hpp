// Fused pointwise kernels of the transformer layer, each a forward/backward pair over plain
// buffers with a naive reference beside it (dropout(GELU) is tensor/activations' gelu_forward). Dropout masks are regenerated (dropout_mask.hpp),
// so the only saved activations are the ones the backward pass cannot recompute cheaply.
#pragma once
#include <cstdint>

#include "tensor/dropout_mask.hpp"

DG_NAMESPACE_BEGIN

// The post-norm residual: sum = x + dropout(a); y = LayerNorm(sum) (weight, bias, eps).
//   x, a, sum, y: (rows, C);  mean, rstd: (rows,) saved with sum for the backward pass.
void add_dropout_layernorm_forward(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                   const real* bias, real* sum, real* y, real* mean, real* rstd, int64_t rows,
                                   int64_t C, double eps);
// Every output is overwritten: dsum (rows, C) (it is dx), da = dsum ⊙ mask (may be nullptr),
// dweight, dbias (C,).
void add_dropout_layernorm_backward(const real* sum, const DropoutMask& mask, const real* weight, const real* mean,
                                    const real* rstd, const real* dy, real* dsum, real* da, real* dweight,
                                    real* dbias, int64_t rows, int64_t C);
void add_dropout_layernorm_forward_ref(const real* x, const real* a, const DropoutMask& mask, const real* weight,
                                       const real* bias, real* y, int64_t rows, int64_t C, double eps);

DG_NAMESPACE_END
