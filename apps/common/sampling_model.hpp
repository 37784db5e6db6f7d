// Everything dg-sample needs from a checkpoint, so that no other file is required: the denoiser,
// the motion normalisation statistics, the skeleton the data was built from, and which speech
// feature the model was trained on.
//
// Read from the checkpoint (SPEC §8; dg-train copies the dataset's groups into it):
//   /model, root attr config          the denoiser (nn/checkpoint)
//   /stats/motion/{mean,std}          motion statistics (dg-prepare's layout), or
//   /stats/{mean,std}                 the same one level up (older files)
//   /skeleton/{names,parents,offsets} the skeleton
//   root attr audio_feature           "zeggs", "zeggs-logmel81" (the built-in 81-d feature) or
//                                     "wavlm", "precomputed", "npy"; absent: 81-d input = built-in
//   root attr audio_normalization     "zscore": speech features are normalised with
//                                     /stats/audio/{mean,std}; "none" or absent: fed as computed
#pragma once
#include <memory>
#include <string>

#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"
#include "nn/denoiser.hpp"

namespace dg {

enum class SpeechSource {
  BuiltIn,      // the 81-d ZeroEGGS log-mel + energy, computed here from the speech file
  Precomputed,  // features computed elsewhere (WavLM, ...), given as .npy / .h5
};

struct SamplingModel {
  std::string path;
  std::unique_ptr<Denoiser> model;  // in eval mode
  NormStats stats;                  // (D) motion statistics
  Skeleton skeleton;
  SpeechSource speech = SpeechSource::BuiltIn;
  std::string audio_feature;        // as stored ("" when absent)
  std::string wavlm_sha256;         // root attr wavlm_sha256: the WavLM file the features came from ("" = not recorded)
  NormStats audio_stats;            // (A) when the model takes z-scored speech features, else empty

  const DenoiserConfig& config() const { return model->config(); }
  // The index of an emotion in the model's one-hot order (case-insensitive), or a dg::Error
  // listing the emotions the model knows.
  int64_t emotion_index(const std::string& name) const;
};

// Loads and checks everything; a checkpoint lacking statistics or skeleton is a dg::Error
// saying what is missing.
SamplingModel load_sampling_model(const std::string& checkpoint);

}  // namespace dg
