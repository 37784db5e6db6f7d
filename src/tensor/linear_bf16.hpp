// The three products of a Linear layer in mixed-precision training (autograd/autocast.hpp),
// each operand rounded to bf16 once per product at most:
//   forward      out (rows, N) = X (rows, K) · Wᵀ + bias   (linear_forward in bf16)
//   input grad   dX  (rows, K) = g (rows, N) · W
//   weight grad  dW  (N, K)    = gᵀ · X
// No bf16 copy outlives its call. W is packed for each product (W for the forward, Wᵀ for dX);
// X is rounded as the loops reach it, each element by one thread per product; g is rounded by
// dX's loop as it reaches it and, for dW, once into gᵀ's pairs (rows · N · 2 bytes for that
// call: gemm_bf16_streamed). Before, W's two packs were cached beside it until the optimizer
// step (a step runs each product once, so they were only held): with a copy of g for both
// products, 30 MB above float32 training's peak RSS for the DSG model at batch 64. Keeping X's
// bf16 copy from the forward would hold half the bytes of every Linear input until the
// backward pass on top of the float32 X, which the graph keeps anyway (the feed-forward
// block's hidden activation, which the graph does not hold, is kept in bf16 instead:
// autograd/ops_fused.hpp).
// The results equal gemm_bf16() on the float32 operands bit for bit.
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// These functions apply: `precision` is bf16 on this CPU, W (N, K) carries no inference pack
// (Tensor::pack_for_gemm: the op then runs in the pack's precision, linear_forward), and the
// product is not empty.
bool linear_bf16_applies(Precision precision, const Tensor& W, int64_t rows);

// dx (rows, K) = g · W when dx, dw (N, K) = gᵀ · X when dw, db (N,) = column_sums(g) when db
// (from dw's rounding pass over g when both are asked for).
void linear_bf16_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw,
                          real* db);

// The layer's input given as bf16 rows instead, X (rows, ldx) of bits, ldx even ≥ K, the pad
// zero (the feed-forward block's GELU output, kept in bf16 between its products):
//   out (rows, N) = X · Wᵀ + bias,   dw (N, K) = gᵀ · X and db (N,) = column_sums(g) (db optional).
// Equal bit for bit to the float32-input functions on X's values.
void linear_bf16_forward_rounded(int64_t rows, const uint16_t* X, int64_t ldx, const Tensor& W, const real* bias,
                                 real* out);
void linear_bf16_weight_grad_rounded(int64_t rows, const real* g, const uint16_t* X, int64_t ldx, const Tensor& W,
                                     real* dw, real* db);

DG_NAMESPACE_END
