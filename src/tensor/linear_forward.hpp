// The forward product of a Linear layer over plain rows, with the bias fused into the kernel:
//   out (rows, N) = X (rows, K) · Wᵀ + bias;  W (N, K), bias (N,) or nullptr.
// Uses the weight's pack when it has one (Tensor::pack_for_gemm, the sampler's case), in the
// pack's precision; any other weight is packed for this call, in `precision` (bf16 where the
// CPU has it: the mixed-precision training products, autograd/autocast.hpp).
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

void linear_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out,
                    Precision precision = Precision::Float32);

DG_NAMESPACE_END
