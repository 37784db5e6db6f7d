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

DG_NAMESPACE_BEGIN

struct DenoiserInput {
  Tensor x_t;              // (B, M, D) noisy motion
  std::vector<int64_t> t;  // (B,) diffusion steps
  Tensor style;            // (B, S) emotion one-hot (or scaled / mixed)
  Tensor seed;             // (B, N, D) seed frames
  Tensor audio;            // (B, M, A) speech features
  Tensor text;             // (B, M, V) word vectors; only when the model has text
  // Condition masks, 1 = keep, 0 = drop, (B,) each. Undefined: drawn (Bernoulli, p =
  // cond_mask_prob, style then seed) from the generator in training mode, all kept in eval.
  Tensor style_keep, seed_keep;
  bool force_mask = false;  // drop style and seed for every sample (the unconditional pass)
};

class Denoiser : public Module {
 public:
  Denoiser(const DenoiserConfig& config, Generator& init);
  const DenoiserConfig& config() const { return config_; }

  // -> x̂0 (B, M, D). `gen` supplies dropout and condition masks in training mode.
  Var forward(const DenoiserInput& in, Generator& gen) const;
  // Throws a dg::Error naming every input whose shape does not fit the model.
  void check_input(const DenoiserInput& in) const;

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

// The training loss of SPEC §2: smooth-L1 (δ = 1), mean over every element.
Var denoiser_loss(const Var& x0_hat, const Tensor& target);

DG_NAMESPACE_END
