// Fused attention and rotary ops (kernels in tensor/attention.hpp and tensor/rotary.hpp).
#pragma once
#include "autograd/var.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// NeoX rotary encoding per head: x (B, L, C), C = heads · hd, positions pos0 … pos0+L−1.
Var rotary(const Var& x, int64_t heads, int64_t pos0);

// PyTorch's multi-head self-attention core on the packed projection:
//   qkv (B, L, 3C) with channels q | k | v, each split into `heads` heads of C/heads
//   -> (B, L, C) = softmax(Q Kᵀ / √hd) V per head, heads reassembled in channel order.
// In training with p > 0 the probabilities are dropped out (mask drawn from gen).
Var packed_self_attention(const Var& qkv, int64_t heads, double p, bool training, Generator& gen);

// The denoiser's cross-local attention, q = k = v = u:
//   u (B, M, C), `heads` heads of C/heads -> (B, M, C); causal, window w, one window of
//   look-back, scores scaled by 1/√hd. M must be a multiple of w.
Var local_self_attention(const Var& u, int64_t heads, int64_t window, double p, bool training, Generator& gen);

DG_NAMESPACE_END
