// The three products of a Linear layer in mixed-precision training (autograd/autocast.hpp),
// each operand rounded to bf16 once per product at most, and the weight once per step:
//   forward      out (rows, N) = X (rows, K) · Wᵀ + bias
//   input grad   dX  (rows, K) = g (rows, N) · W
//   weight grad  dW  (N, K)    = gᵀ · X
// W comes from its cached bf16 packs (Tensor::bf16_product_pack: rounded once per optimizer
// step, the forward's and the input gradient's layout). g is rounded once for both backward
// products (BF16Rows). X is rounded as the loops reach it, each element by one thread, in the
// forward and again in dW: keeping its bf16 copy from the forward would hold half the bytes of
// every Linear input until the backward pass on top of the float32 X, which the graph keeps
// anyway (peak memory would then exceed float32 training's). No whole-matrix copy of X is made.
// The results equal gemm_bf16() on the float32 operands bit for bit.
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// These functions apply: `precision` is bf16 on this CPU, W (N, K) carries no inference pack
// (Tensor::pack_for_gemm: the op then runs in the pack's precision, linear_forward), and the
// product is not empty.
bool linear_bf16_applies(Precision precision, const Tensor& W, int64_t rows);

// out (rows, N) = X · Wᵀ + bias (bias (N,) or nullptr).
void linear_bf16_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out);

// dx (rows, K) = g · W when dx, dw (N, K) = gᵀ · X when dw.
void linear_bf16_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw);

DG_NAMESPACE_END
