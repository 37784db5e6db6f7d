// The training dataset: ONE HDF5 file written by `dg-prepare` and read by the trainer.
//
// Layout (version 1). Features are stored raw (not normalised), float32, at `fps` (20):
//
//   /                         attrs: format = "deepgesture-dataset", version = 1 (int),
//                                    fps (double), window = 88, stride = 10 (int),
//                                    motion_dim, audio_dim, text_dim (int; text_dim 0 = no text),
//                                    audio_feature ("zeggs-logmel81" | "precomputed"),
//                                    styles (the one-hot order, comma-separated),
//                                    config (the configuration used, YAML text),
//                                    audio_windows (int, optional; 1 = /clips/*/audio_windows),
//                                    wavlm_mode ("dsg-windows" | "whole"), wavlm_sha256, wavlm_file
//                                    (optional: the WavLM file dg-prepare --wavlm ran)
//   /clip_names               strings (C): the clip order the window index refers to
//   /clips/<name>/motion      float32 (F, motion_dim)  the 1141-d features of SPEC §5
//   /clips/<name>/audio       float32 (F, audio_dim)   speech features, frame-aligned with motion
//   /clips/<name>/text        float32 (F, text_dim)    word vectors per frame (only if text_dim > 0)
//   /clips/<name>/audio_windows float32 (n, window, audio_dim)  only if the root attr audio_windows = 1:
//                             the speech features of window k (first frame k·stride), computed on
//                             that window's own stretch of speech (DSG's WavLM training cache)
//                             attrs on the group: style (string), style_index (int, into styles),
//                                    split ("train" | "valid"), source (string), frames (int)
//   /windows/train            int64 (n, 2): (clip index into /clip_names, first frame)
//   /windows/valid            int64 (m, 2)
//                             windows of `window` frames every `stride` frames; a clip of F frames
//                             has ⌊(F − window)/stride⌋ of them (DSG's count; 0 if F < window)
//   /stats/motion/{mean,std}  float64 (motion_dim), attr std_floor: population statistics over
//                             all train frames; normalise with (x − mean)/max(std, std_floor)
//   /stats/audio/{mean,std}   float64 (audio_dim), the same for the speech features (unused by DSG)
//   /skeleton/{names,parents,offsets}  the skeleton the motion came from (offsets joints×3, cm)
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data/feature_matrix.hpp"
#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"

DG_NAMESPACE_BEGIN

class H5File;

constexpr const char* kDatasetFormat = "deepgesture-dataset";
constexpr int64_t kDatasetVersion = 1;

// The six emotions of DSG/DeepGesture in one-hot order (SPEC §7).
const std::vector<std::string>& zeggs_emotions();

struct WindowSpec {
  int64_t window = 88, stride = 10;
  // ⌊(F − window)/stride⌋, or 0 when F < window.
  int64_t count(int64_t frames) const;
};

// The WavLM file a dataset's speech features came from, and how it was called.
struct WavLMRecord {
  std::string mode;    // "dsg-windows" | "whole"; "" = the features are not ours from WavLM
  std::string sha256;  // of the WavLM .pt
  std::string file;    // as given to dg-prepare
  bool empty() const { return mode.empty(); }
};

struct DatasetHeader {
  double fps = 20;
  WindowSpec windows;
  int64_t motion_dim = 0, audio_dim = 0, text_dim = 0;
  std::string audio_feature = "zeggs-logmel81";
  std::vector<std::string> styles;
  std::string config_yaml;
  bool audio_windows = false;  // the clips hold per-window speech features (/audio_windows)
  WavLMRecord wavlm;           // empty unless dg-prepare ran WavLM
};

// One clip ready to be stored.
struct PreparedClip {
  std::string name, style, split, source;  // split: "train" | "valid"
  int style_index = -1;
  FeatureMatrix motion, audio, text;        // (F, motion_dim), (F, audio_dim), (F, text_dim) or empty
  // With the header's audio_windows: (count·window, audio_dim), window k in rows [k·window, (k+1)·window).
  FeatureMatrix audio_windows;
  // The 16 kHz speech, kept only while a speech encoder still has to compute `audio`.
  std::vector<float> speech_16k;
  Skeleton skeleton;
  double source_seconds = 0;                // length of the recording the clip came from
  int64_t frames() const { return motion.rows(); }
};

// Writes clips as they come, then the index, statistics and skeleton.
class DatasetWriter {
 public:
  DatasetWriter(H5File& file, DatasetHeader header);
  // Checks widths, the skeleton's joint names against the first clip, and duplicate names:
  // a dg::Error saying what is wrong with the clip.
  void check(const PreparedClip& clip) const;
  // check(), then writes the clip. An error after check() is one of the file (a full disk).
  void add(const PreparedClip& clip);
  // Writes /clip_names, /windows, /stats, /skeleton. A dg::Error if no train clip was added.
  void finish();
  int64_t windows(const std::string& split) const;

 private:
  H5File& file_;
  DatasetHeader header_;
  std::vector<std::string> names_;
  std::vector<int64_t> train_windows_, valid_windows_;  // flattened (n, 2)
  NormStatsAccumulator motion_stats_, audio_stats_;
  Skeleton skeleton_;
  bool have_skeleton_ = false;
};

// What a reader needs to check before training on a file.
struct DatasetInfo {
  DatasetHeader header;
  std::vector<std::string> clip_names;
  int64_t train_windows = 0, valid_windows = 0;
};
DatasetInfo read_dataset_info(const H5File& file);

DG_NAMESPACE_END
