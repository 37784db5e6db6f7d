// The forward product of a Linear layer over plain rows, with the bias fused into the kernel:
//   out (rows, N) = X (rows, K) · Wᵀ + bias;  W (N, K), bias (N,) or nullptr.
// Uses the weight's pack when it has one (Tensor::pack_for_gemm, the sampler's case); any
// other weight is packed for this call.
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

void linear_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out);

DG_NAMESPACE_END
