// A stack of post-norm transformer encoder layers (nn.TransformerEncoderLayer: ReLU replaced by
// exact GELU, norm_first = False) for inference: no dropout, no graph, weights packed.
//
// Per layer, over x (B·L, C):
//   qkv = x · in_projᵀ + b                       (B·L, 3C)
//   a   = attention(qkv, heads) · out_projᵀ + b  (B·L, C)
//   s   = LayerNorm1(x + a)
//   x   = LayerNorm2(s + GELU(s · linear1ᵀ + b1) · linear2ᵀ + b2)
//
// Why a kernel of its own: at batch 1 a layer is eight small steps, and giving each its own
// parallel region costs a thread wake-up per step (~20 µs each under OMP_WAIT_POLICY=PASSIVE,
// 1.5 ms per denoiser forward). Here the team enters ONE parallel region for the whole stack and
// splits the B·L rows: every step but attention reads only its own rows, so a thread runs a
// whole layer on its rows and the team meets once per layer, before attention reads the keys
// and values of all rows. The qkv buffer alternates between two copies, so a thread that is
// already writing layer l + 1's projections never overwrites what a slower thread still reads.
// Measured (dg-bench model, loaded machine, 2 runs): the 8-layer stack at batch 1 costs 13.0-13.9
// ms of CPU here vs 13.8-14.3 ms layer by layer (1.02-1.06x); its gain is wall time, the wake-ups
// above, which CPU time does not count.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

struct EncoderLayerWeights {
  // The PyTorch parameters of nn.TransformerEncoderLayer: biases (out,), LayerNorm (C,), and
  // the four weight matrices W (out, in) packed for the inference GEMM.
  const real *in_proj_bias, *out_proj_bias, *linear1_bias, *linear2_bias;  // (3C,), (C,), (F,), (C,)
  const real *norm1_weight, *norm1_bias, *norm2_weight, *norm2_bias;       // (C,) each
  const PackedMatrix *in_proj = nullptr, *out_proj = nullptr, *linear1 = nullptr, *linear2 = nullptr;
};

struct EncoderShape {
  int64_t batch, len, width, heads, ff;  // B, L, C, H, F
  double eps = 1e-5;                     // LayerNorm
};

// x (B·L, C) is overwritten with the output of all layers. Its reference is the composed layer
// (TransformerEncoderLayer::forward_composed), in double (tests/nn) and float (tests/model).
void encoder_inference(const EncoderShape& s, const std::vector<EncoderLayerWeights>& layers, real* x);

DG_NAMESPACE_END
