// torch.nn.MultiheadAttention (self-attention, packed in_proj) and the post-norm
// TransformerEncoderLayer of torch 1.9 with GELU (SPEC §1 step 11).
#pragma once
#include <memory>
#include <vector>

#include "nn/layers.hpp"
#include "nn/encoder_inference.hpp"

DG_NAMESPACE_BEGIN

// Self-attention: x (B, L, C) -> (B, L, C). in_proj_weight (3C, C) rows q | k | v,
// in_proj_bias (3C,), out_proj (C -> C). Probability dropout p in training.
class MultiheadAttention : public Module {
 public:
  MultiheadAttention(int64_t width, int64_t heads, double dropout, Generator& init);
  Var forward(const Var& x, Generator& gen) const;
  // The heads' output before out_proj, (B, L, C) (the fused layer applies out_proj itself).
  Var attend(const Var& x, Generator& gen) const;
  int64_t heads() const { return heads_; }
  Var in_proj_weight, in_proj_bias;
  Linear out_proj;

 private:
  int64_t heads_;
  double dropout_;
};

//   a = MHA(s); s = LN1(s + drop(a)); f = linear2(drop(GELU(linear1(s)))); s = LN2(s + drop(f))
class TransformerEncoderLayer : public Module {
 public:
  TransformerEncoderLayer(int64_t width, int64_t heads, int64_t ff_size, double dropout, Generator& init);
  // (B, L, C) -> (B, L, C), fused kernels: the training path. Why a copy of forward_composed:
  // it keeps neither the out_proj/linear2 outputs nor the GELU activation alive (recomputed in
  // backward), and its dropout masks are regenerated. dg-bench model (loaded machine, 2 runs):
  // the 8-layer stack's training step at batch 64 costs 2.30-2.33 s of CPU fused vs 2.38-2.39 s
  // composed (1.03-1.04x); the saving is mostly memory.
  Var forward(const Var& x, Generator& gen) const;
  // The same layer from the primitive ops: the definition, kept as the reference the fused
  // layer and the inference kernel are tested against (float32: tests/model/test_encoder_
  // equivalence.cpp; double: tests/nn). Both draw the same dropout masks from `gen`.
  Var forward_composed(const Var& x, Generator& gen) const;
  // This layer's weights for encoder_inference, or false when they are not all packed.
  bool inference_weights(EncoderLayerWeights& out) const;
  MultiheadAttention self_attn;
  Linear linear1, linear2;
  LayerNorm norm1, norm2;
  Dropout dropout, dropout1, dropout2;
};

// A stack of layers, x (B, L, C) -> (B, L, C). Takes the fused inference kernel
// (nn/encoder_inference.hpp: one parallel region for the whole stack) when nothing needs a
// graph or dropout — eval mode, gradient recording off, every layer's weights packed
// (Module::pack_weights, as the sampler does) — and runs layer by layer otherwise.
Var encoder_forward(const std::vector<std::unique_ptr<TransformerEncoderLayer>>& layers, const Var& x,
                    Generator& gen);

DG_NAMESPACE_END
