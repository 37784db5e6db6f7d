// The training windows of one split of a dg-prepare dataset (layout: data/dataset_file.hpp),
// gathered into TrainBatches: motion normalised with the dataset's /stats/motion, speech
// normalised with /stats/audio or as stored (AudioNormalization), text as stored, the style as
// a one-hot in the model's order.
//
// Two ways to hold the data, same batches bit for bit:
//   memory  the clips the split uses are read once; a batch copies its windows. Fastest.
//   stream  the file stays open and a batch reads just its windows' rows. The full ZeroEGGS
//           set with WavLM features is about 5 GB, more than a small machine should hold.
// `auto` keeps a split in memory up to kAutoMemoryBytes and streams it beyond.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "data/dataset_file.hpp"
#include "tensor/h5.hpp"
#include "diffusion/trainer.hpp"

DG_NAMESPACE_BEGIN

enum class DataLoading { Auto, Memory, Stream };
DataLoading parse_data_loading(const std::string& name);  // "auto" | "memory" | "stream"

// How speech features enter the model. The built-in log-mel + energy feature has per-dimension
// means up to 9 with standard deviations of 0.01-0.16, so as stored its frame-to-frame changes
// barely move the audio Linear's output; z-scored they do. DSG feeds WavLM features as they are.
enum class AudioNormalization { None, ZScore };
AudioNormalization parse_audio_normalization(const std::string& name);  // "none" | "zscore"

class WindowDataset {
 public:
  static constexpr int64_t kAutoMemoryBytes = int64_t{2} << 30;

  // Checks every window against its clip and, in memory, loads the clips the split's windows
  // use. `styles` is the model's one-hot order; a clip whose style is not in it is an error
  // naming both. text: whether batches carry text.
  WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                int64_t window, bool text, DataLoading loading = DataLoading::Auto,
                AudioNormalization audio = AudioNormalization::None);
  ~WindowDataset();

  int64_t size() const { return static_cast<int64_t>(windows_.size()); }
  const DatasetHeader& header() const { return header_; }
  bool streaming() const { return file_ != nullptr; }
  // Bytes of motion, speech and text the split's clips hold (what memory mode keeps).
  int64_t clip_bytes() const { return clip_bytes_; }
  // The windows `ids` → a batch (B = ids.size()).
  TrainBatch batch(const std::vector<int64_t>& ids) const;

  // The header, after checking that this is a dataset file.
  static DatasetHeader read_header(const std::string& path);

 private:
  struct Clip {
    std::string name;
    int64_t frames = 0;
    int64_t style = 0;              // index into the model's styles
    std::vector<real> motion;       // (F, D) normalised; memory mode only
    std::vector<real> audio, text;  // (F, A) or per-window (n, M, A) normalised as configured, (F, V); memory only
  };
  // One window's rows into the batch row pointers: motion normalised, speech and text as stored.
  void read_window(const Clip& clip, int64_t start, real* motion, real* audio, real* text) const;
  struct Window {
    int64_t clip, start;
  };
  DatasetHeader header_;
  int64_t window_ = 0, n_styles_ = 0;
  bool text_ = false;
  int64_t clip_bytes_ = 0;
  // (x − mean) / scale per column, in double, over (frames, dim) rows.
  struct Scaling {
    std::vector<double> mean, scale;  // (dim,); empty = rows pass unchanged
    void apply(real* rows, int64_t frames) const;
  };
  Scaling motion_scaling_, audio_scaling_;
  std::unique_ptr<H5File> file_;      // stream mode: kept open for read_rows
  std::vector<Clip> clips_;
  std::vector<Window> windows_;
};

DG_NAMESPACE_END
