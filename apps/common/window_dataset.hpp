// The training windows of one split of a dg-prepare dataset (layout: data/dataset_file.hpp),
// gathered into TrainBatches: motion normalised with the dataset's /stats/motion, speech and
// text as stored, the style as a one-hot in the model's order. The clips the split uses are
// loaded into memory once; a batch copies its windows.
#pragma once
#include <string>
#include <vector>

#include "data/dataset_file.hpp"
#include "diffusion/trainer.hpp"

namespace dg {

class WindowDataset {
 public:
  // Loads the clips that split's windows use. `styles` is the model's one-hot order; a clip
  // whose style is not in it is an error naming both. text: whether batches carry text.
  WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                int64_t window, bool text);

  int64_t size() const { return static_cast<int64_t>(windows_.size()); }
  const DatasetHeader& header() const { return header_; }
  // The windows `ids` → a batch (B = ids.size()).
  TrainBatch batch(const std::vector<int64_t>& ids) const;

  // The header, after checking that this is a dataset file.
  static DatasetHeader read_header(const std::string& path);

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
  DatasetHeader header_;
  int64_t window_ = 0, n_styles_ = 0;
  bool text_ = false;
  std::vector<Clip> clips_;
  std::vector<Window> windows_;
};

}  // namespace dg
