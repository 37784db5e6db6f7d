// The DSG / DeepGesture denoiser G(x_t, t, c) of SPEC §1, predicting x0.
//
// Parameter names are DSG's PyTorch state_dict names; sizes come from DenoiserConfig, so the
// published model (9,001,781 parameters; 9,021,045 with text) and the tiny test models are
// the same code.
#pragma once
#include <memory>
#include <vector>

#include "nn/denoiser_config.hpp"
#include "nn/timestep.hpp"
#include "nn/transformer.hpp"
#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

struct DenoiserInput {
  Tensor x_t;              // (B, M, D) noisy motion
  std::vector<int64_t> t;  // (B,) diffusion steps
  Tensor style;            // (B, S) emotion one-hot (or scaled / mixed)
  Tensor seed;             // (B, N, D) seed frames
  Tensor audio;            // (B, M, A) speech features
  Tensor text;             // (B, M, V) word vectors; only when the model has text
  // Condition masks, 1 = keep, 0 = drop, (B,) each; undefined = all kept. The model never draws
  // them: training's condition dropout is drawn by diffusion/condition_masks (Trainer::make_input).
  Tensor style_keep, seed_keep;
  bool force_mask = false;  // drop style and seed for every sample (the unconditional pass)
};

class Denoiser : public Module {
 public:
  Denoiser(const DenoiserConfig& config, Generator& init);
  const DenoiserConfig& config() const { return config_; }

  // -> x̂0 (B, M, D). `gen` supplies the dropout masks in training mode.
  Var forward(const DenoiserInput& in, Generator& gen) const;
  // check_denoiser_input with this model's configuration.
  void check_input(const DenoiserInput& in) const;
  // Steps 1-4 without the timestep: concat(E, S) (B, C), the masked style and seed embeddings.
  Var global_condition(const DenoiserInput& in) const;
  // Steps 8-12 from the global token z (B, C) and the fused frames m (B, M, C) -> x̂0 (B, M, D).
  Var forward_from_fusion(const Var& z, const Var& m, Generator& gen) const;

  TimestepEmbedder embed_timestep;
  Linear embed_style;   // emotion -> style_latent
  Linear embed_text;    // DSG's name for the seed layer: N·D (feature-major) -> seed_latent
  Linear audio_feature_map;                  // "WavEncoder.audio_feature_map"
  std::unique_ptr<Linear> text_feature_map;  // "text_linear_encoder.text_feature_map" (text models)
  Linear pose_embedding;                     // "input_process.poseEmbedding"
  Linear input_process2;                     // (C + C + audio_latent) -> C
  std::vector<std::unique_ptr<TransformerEncoderLayer>> layers;  // "seqTransEncoder.layers.i"
  Linear pose_final;                         // "output_process.poseFinal"

 private:
  DenoiserConfig config_;
};

// The eval forward over the steps of one clip, the samplers' case: only x_t and t change from
// step to step, so what depends on the condition alone is computed once, in the constructor:
//   zc = concat(E, S)        (B, C)      the style and seed embeddings (at batch 1 the seed
//                                        layer is a GEMV streaming 1.75 M weights)
//   A  = A' [+ V']           (B, M, Ca)  the speech (+ text) embedding
// and input_process2 over concat(Z, X, A) runs as its three column blocks (W = [W_z | W_x | W_a]),
// each continuing the sums of the one before (gemm_packed_accumulate):
//   m = ((b + Z · W_zᵀ) + X · W_xᵀ) + A · W_aᵀ
// Z's M rows are all the one token z = zc + T, so b + Z · W_zᵀ is computed on one row per
// batch element and copied to its M rows. A step is then T, X = pose_embedding(x_t), the three
// blocks and steps 8-12 of Denoiser::forward, by the same code: the result equals
// Denoiser::forward in eval mode bit for bit, in float32 and in bf16
// (tests/model/test_denoiser_clip.cpp). The model must stay unchanged while this object lives.
class DenoiserClip {
 public:
  // condition: x_t and t are ignored but for their shapes (check_denoiser_input). The column
  // blocks are packed in `precision`, which must be the model's own (Module::pack_weights;
  // float32 for unpacked weights) for the bits above.
  DenoiserClip(const Denoiser& model, const DenoiserInput& condition, Precision precision = Precision::Float32);
  // x_t (B, M, D) at steps t (B,) -> x̂0 (B, M, D), no graph.
  Tensor forward(const Tensor& x_t, const std::vector<int64_t>& t) const;
  int64_t batch() const { return batch_; }

 private:
  const Denoiser& model_;
  int64_t batch_;
  Tensor zc_;     // (B, C)
  Tensor audio_;  // (B, M, Ca)
  std::unique_ptr<PackedMatrix> w_z_, w_x_, w_a_;  // input_process2's columns: (C, C), (C, C), (C, Ca)
};

// Throws a dg::Error naming every input whose shape does not fit `config`, and the training
// target (B, M, D) when one is given.
void check_denoiser_input(const DenoiserConfig& config, const DenoiserInput& in, const Tensor& target = Tensor());

DG_NAMESPACE_END
