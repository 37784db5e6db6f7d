// The forward product of a Linear layer over plain rows, choosing the kernel by the weight:
//   out (rows, N) = X (rows, K) · Wᵀ + bias;  W (N, K), bias (N,) or nullptr.
// A weight packed by Tensor::pack_for_gemm goes through gemm_packed (the sampler's case);
// any other through the general gemm.
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

void linear_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out);

DG_NAMESPACE_END
