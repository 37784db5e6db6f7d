// The products of a Linear layer over plain rows. The forward, with the bias fused into the kernel:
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

// The backward products, each skipped when its output is nullptr:
//   dx (rows, K) = g (rows, N) · W,   dw (N, K) = gᵀ · X (rows, K),   db (N,) = Σ_rows g
// in `precision`: the mixed-precision trio of linear_bf16.hpp where it applies, gemm_in()
// otherwise. db is column_sums(g) (reduce.hpp) in both: under bf16 it comes out of dw's pass
// that rounds gᵀ (g is the backward's largest operand, and this saves reading it once more).
void linear_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw, real* db,
                     Precision precision = Precision::Float32);

DG_NAMESPACE_END
