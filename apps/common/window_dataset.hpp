// The training windows of one split of a dg-prepare dataset, gathered into TrainBatches.
//
// Dataset layout read here (HDF5, written by dg-prepare):
//   /clips/<name>/motion   float (F, D)  20 fps motion features, not normalised
//   /clips/<name>/audio    float (F, A)  speech features at the motion rate
//   /clips/<name>/text     float (F, V)  word vectors (datasets built with text)
//                           attrs: style (string), split ("train" | "valid")
//   /windows/<split>       int64 (W, 2)  (clip number in sorted /clips order, first frame)
//   /stats/mean, /stats/std  float64 (D,)  normalisation: (x − mean) / max(std, 0.01)
//   /skeleton/...          copied verbatim into checkpoints
//   root attrs: window (frames per window), audio_feature, styles (comma-separated, optional)
// The clips of the split are loaded into memory once, normalised; a batch copies its windows.
#pragma once
#include <string>
#include <vector>

#include "diffusion/trainer.hpp"

namespace dg {

struct DatasetInfo {
  int64_t motion_dim = 0, audio_dim = 0, text_dim = 0, window = 0;
  std::string audio_feature;
};

class WindowDataset {
 public:
  // Loads the clips that split's windows use. `styles` is the model's one-hot order; a clip
  // whose style is not in it is an error naming both. text: whether batches carry text.
  WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                int64_t window, bool text);

  int64_t size() const { return static_cast<int64_t>(windows_.size()); }
  const DatasetInfo& info() const { return info_; }
  // The windows `ids` → a batch (B = ids.size()).
  TrainBatch batch(const std::vector<int64_t>& ids) const;

  static DatasetInfo read_info(const std::string& path);

 private:
  struct Clip {
    std::string name;
    int64_t frames = 0;
    int64_t style = 0;              // index into the model's styles
    std::vector<real> motion;       // (F, D) normalised
    std::vector<real> audio, text;  // (F, A), (F, V)
  };
  struct Window {
    int64_t clip, start;
  };
  DatasetInfo info_;
  int64_t window_ = 0, n_styles_ = 0;
  bool text_ = false;
  std::vector<Clip> clips_;
  std::vector<Window> windows_;
};

}  // namespace dg
