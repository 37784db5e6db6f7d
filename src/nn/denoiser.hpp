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

// Throws a dg::Error naming every input whose shape does not fit `config`, and the training
// target (B, M, D) when one is given.
void check_denoiser_input(const DenoiserConfig& config, const DenoiserInput& in, const Tensor& target = Tensor());

DG_NAMESPACE_END
