// LayerNorm over the last axis, fused: one pass for the statistics, one for the output.
//
//   x, y: (rows, C);  weight, bias: (C,);  mean, rstd: (rows,) saved for the backward pass
//   y = (x − mean) · rstd · weight + bias,   rstd = 1 / sqrt(var + eps), var biased (÷C)
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

void layernorm_forward(const real* x, const real* weight, const real* bias, real* y, real* mean, real* rstd,
                       int64_t rows, int64_t C, double eps);
// dx (rows, C) and dweight, dbias (C,) are overwritten (the rule in autograd/var.hpp:
// BackwardContext::add); dweight, dbias may be nullptr.
void layernorm_backward(const real* x, const real* weight, const real* mean, const real* rstd, const real* dy,
                        real* dx, real* dweight, real* dbias, int64_t rows, int64_t C);
void layernorm_forward_ref(const real* x, const real* weight, const real* bias, real* y, int64_t rows, int64_t C,
                           double eps);

DG_NAMESPACE_END
