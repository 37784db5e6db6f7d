// Everything dg-sample needs from a checkpoint, so that no other file is required: the denoiser,
// the motion normalisation statistics, the skeleton the data was built from, and which speech
// feature the model was trained on.
//
// Read from the checkpoint (docs/checkpoint.md; dg-train copies the dataset's groups into it):
//   /model, root attr config          the denoiser (nn/checkpoint)
//   /diffusion attrs schedule, steps  the diffusion process it was trained for (absent: cosine, 1000)
//   root attr dataset_config          how the dataset was built: the precomputed speech features'
//                                     frame rate and the word-vector file, used as defaults
//   /stats/motion/{mean,std}          motion statistics (dg-prepare's layout), or
//   /stats/{mean,std}                 the same one level up (older files)
//   /skeleton/{names,parents,offsets} the skeleton
//   root attr audio_feature           "zeggs", "zeggs-logmel81" (the built-in 81-d feature) or
//                                     "wavlm", "precomputed", "npy"; absent: 81-d input = built-in
//   root attrs wavlm_mode, wavlm_sha256, wavlm_file   how WavLM made the speech features, when it did
//   root attr audio_normalization     "zscore": speech features are normalised with
//                                     /stats/audio/{mean,std}; "none" or absent: fed as computed
//   /sampling/emotion_seeds (S, N, D) each emotion's mean normalised seed over its training
//                                     windows (dg-train writes it); absent: clip 0 starts from zeros
//   root attrs sample_steps, sample_eta, sample_guidance, sample_guide_against,
//              sample_smooth_window, sample_smooth_order
//                                     how to sample the model (its training config's `sample`
//                                     section): the defaults of the options the command line
//                                     does not set; absent (imported models): the programs' own
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"
#include "diffusion/schedule.hpp"
#include "diffusion/train_checkpoint.hpp"
#include "nn/denoiser.hpp"

namespace dg {

enum class SpeechSource {
  BuiltIn,      // the 81-d ZeroEGGS log-mel + energy, computed here from the speech file
  Precomputed,  // features computed elsewhere (WavLM, ...), given as .npy / .h5
};

// A checkpoint's recorded sampler settings; each is unset where the checkpoint has none.
struct RecommendedSampling {
  std::optional<int64_t> steps;              // DDIM steps
  std::optional<double> eta, guidance;
  std::optional<std::string> guide_against;  // style+seed | style | silence
  std::optional<int64_t> smooth_window;      // 0 = no smoothing
  std::optional<int64_t> smooth_order;
};

struct SamplingModel {
  std::string path;
  std::unique_ptr<Denoiser> model;  // in eval mode
  NormStats stats;                  // (D) motion statistics
  Skeleton skeleton;
  SpeechSource speech = SpeechSource::BuiltIn;
  std::string audio_feature;        // as stored ("" when absent)
  std::string wavlm_sha256;         // root attr wavlm_sha256: the WavLM file the features came from ("" = not recorded)
  std::string wavlm_mode;           // root attr wavlm_mode: "dsg-windows" | "whole" ("" = not recorded)
  std::string wavlm_file;           // root attr wavlm_file: that file's name when the dataset was built
  NormStats audio_stats;            // (A) when the model takes z-scored speech features, else empty
  DiffusionSpec diffusion;          // the trained process (T steps)
  NoiseSchedule schedule;           // diffusion.make()
  double audio_fps = 0;             // frame rate of the training set's precomputed speech features (0 = unknown)
  std::string word_vectors;         // the word-vector file the training set was built with ("" = unknown/none)
  Tensor emotion_seeds;             // (S, N, D) normalised, or undefined when the checkpoint has none
  RecommendedSampling recommended;  // the sample_* root attributes

  const DenoiserConfig& config() const { return model->config(); }
  // Trained on WavLM features: recorded by dg-prepare --wavlm (through dg-train) or by dg-import.
  bool wavlm_features() const { return !wavlm_mode.empty() || audio_feature == "wavlm"; }
  // The index of an emotion in the model's one-hot order (case-insensitive), or a dg::Error
  // listing the emotions the model knows.
  int64_t emotion_index(const std::string& name) const;
};

// Loads and checks everything; a checkpoint lacking statistics or skeleton is a dg::Error
// saying what is missing.
SamplingModel load_sampling_model(const std::string& checkpoint);

}  // namespace dg
