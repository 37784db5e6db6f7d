// Mixed precision for the products of the graph, as torch.autocast(dtype=torch.bfloat16) does
// on a CPU (its matmul, linear and bmm): inside an AutocastGuard(Precision::BF16) scope, the
// Linear products — forward (linear, and the fused layers' projections) and both backward
// products (dX, dW) of the ops recorded there — and the attention's per-head products (q·kᵀ,
// P·v and their four backward products, tensor/attention.hpp) round their inputs to bf16 and
// sum in float32 (tensor/gemm_bf16.hpp). Everything else stays float32: parameters (the master
// weights), gradients, optimizer state, LayerNorm, softmax, GELU, losses and reductions. An op records the precision it ran
// with, so its backward pass uses the same whatever scope the backward call is in.
//
// Where the CPU lacks AVX512-BF16 the products run in float32 (effective_precision()).
// Thread-local, like NoGradGuard.
#pragma once
#include "tensor/bf16.hpp"

DG_NAMESPACE_BEGIN

// The precision ops record now: Float32 unless an AutocastGuard says otherwise (before the CPU
// check; the products apply effective_precision()).
Precision autocast_precision();

class AutocastGuard {
 public:
  explicit AutocastGuard(Precision precision);
  ~AutocastGuard();
  AutocastGuard(const AutocastGuard&) = delete;
  AutocastGuard& operator=(const AutocastGuard&) = delete;

 private:
  Precision saved_;
};

DG_NAMESPACE_END
