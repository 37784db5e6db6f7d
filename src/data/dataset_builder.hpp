// Builds the one-file training dataset (layout in data/dataset_file.hpp) from clip sources:
// clips are prepared in parallel (one per thread), written in source order, and a clip that
// fails is reported by name and skipped — or, with `strict`, stops the build. The output is
// written atomically: a failed build leaves no file (and an older one untouched).
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "data/clip_pipeline.hpp"

DG_NAMESPACE_BEGIN

// Speech features from a model outside this layer (dg-prepare wires WavLM in). `encode` fills a
// clip's `audio` (and with `audio_windows` its `audio_windows`) from its `speech_16k`; it runs
// once per clip, in clip order, outside the per-clip parallel section, so the model has the
// whole thread team. A dg::Error it throws fails that clip like any other clip error.
struct SpeechEncoder {
  std::function<void(PreparedClip& clip)> encode;
  bool audio_windows = false;
  WavLMRecord wavlm;  // recorded in the dataset's root attributes
};

struct DatasetBuildOptions {
  ClipPipelineOptions clip;
  SpeechEncoder encoder;  // used when encoder.encode is set (then clip.external_encoder is set too)
  StyleMapping styles;  // styles empty = every style found
  WindowSpec windows;
  bool strict = false;
  std::string config_yaml;          // stored as the root attribute `config`
  std::string word_vectors;         // .bin or .vec; empty = no text features
  bool subword_vectors = false;     // .bin only: n-gram vectors for unknown words
};

struct StyleSummary {
  std::string style;
  int64_t train_clips = 0, valid_clips = 0, train_windows = 0, valid_windows = 0;
  double minutes = 0;  // at the dataset rate
};

struct DatasetBuildReport {
  std::vector<StyleSummary> styles;                          // in one-hot order
  std::vector<std::pair<std::string, std::string>> failures;  // (clip, message)
  int64_t clips = 0, filtered_by_style = 0;
  double source_seconds = 0;  // of motion read
  double wall_seconds = 0;
};

using BuildProgress = std::function<void(size_t done, size_t total, const std::string& clip)>;

DatasetBuildReport build_dataset(std::vector<ClipSource> sources, DatasetBuildOptions options,
                                 const std::string& output_path, const BuildProgress& progress = {});

DG_NAMESPACE_END
