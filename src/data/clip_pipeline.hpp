// One clip from its files to the frame-aligned features the dataset stores: the 1141-d motion
// features, the speech features (built-in 81-d or precomputed) and the word vectors, all at the
// dataset rate (20 fps), F frames each, F = the motion's frame count at that rate.
#pragma once
#include <string>

#include "data/clip_sources.hpp"
#include "data/dataset_file.hpp"
#include "data/speech_feature.hpp"
#include "data/speech_input.hpp"
#include "data/word_vectors.hpp"

DG_NAMESPACE_BEGIN

struct ClipPipelineOptions {
  double fps = 20;
  SpeechInputOptions speech;     // 16 kHz, static −23 LUFS gain
  SpeechFeatureConfig builtin;   // the 81-d feature (ZeroEGGS' −20 LUFS step included)
  // Precomputed speech features instead of the built-in ones: <dir>/<clip name><ext>
  // (.npy or .h5 with dataset `precomputed_h5_dataset`) at `precomputed_fps`.
  std::string precomputed_dir, precomputed_ext = ".npy", precomputed_h5_dataset = "/features";
  double precomputed_fps = 50;
  // Neither: leave `audio` empty and keep the speech in PreparedClip::speech_16k for a speech
  // encoder the dataset builder runs afterwards (dg-prepare --wavlm).
  bool external_encoder = false;
  const WordVectors* words = nullptr;  // no text features when null
  std::string textgrid_tier = "words";
  bool require_words = true;           // with text on, a clip without a transcript fails
  double max_length_mismatch_s = 1.0;  // speech and motion durations must agree this well
};

int64_t audio_dim_of(const ClipPipelineOptions& options);  // 81, or the precomputed/encoder width (-1 = unknown yet)

// The words of a source (read and normalised; release takes scaled by their speed ratio);
// empty when it has no transcript.
std::vector<TimedWord> words_of(const ClipSource& source, const std::string& tier);

// Every failure is a dg::Error whose message names the clip's files.
PreparedClip prepare_clip(const ClipSource& source, const ClipPipelineOptions& options, const StyleMapping& styles);

DG_NAMESPACE_END
