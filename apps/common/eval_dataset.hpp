// A dg-prepare dataset as the evaluation programs read it: its clips, each held-out clip's
// stored speech (to sample from) and its recorded motion decoded to BVH (the ground truth),
// checked against the model that will be sampled.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/bvh.hpp"
#include "data/dataset_file.hpp"
#include "sample_job.hpp"
#include "sampling_model.hpp"
#include "tensor/h5.hpp"

namespace dg {

struct StoredClip {
  std::string name, split, style, source;  // attributes of /clips/<name>
  int64_t frames = 0;
};

class EvalDataset {
 public:
  // A dg::Error naming the file when it is not a dataset, or its widths or rate do not match
  // the model.
  EvalDataset(const std::string& path, const SamplingModel& model);

  const std::string& path() const { return path_; }
  const DatasetHeader& header() const { return info_.header; }
  std::vector<StoredClip> clips(const std::string& split) const;  // "train" | "valid"
  // The model's index of the clip's emotion (case-insensitive), -1 when the model lacks it.
  int emotion_of(const StoredClip& clip) const;

  // The stored motion decoded to 60 fps BVH on the model's skeleton with the settings'
  // upsampling and no smoothing: the recording as it is.
  Bvh truth_bvh(const StoredClip& clip, const SampleSettings& settings) const;
  // (frames, audio_dim) stored speech features.
  std::vector<double> speech(const StoredClip& clip, Shape* shape) const;
  // The stored speech as a (frames, audio_dim) .npy dg-sample reads (at the dataset rate).
  void write_speech_npy(const StoredClip& clip, const std::string& path) const;
  // The waveform beside the clip's source BVH (as recorded, or relative to the dataset's
  // folder); "" when there is none.
  std::string waveform(const StoredClip& clip) const;

 private:
  std::string path_;
  std::unique_ptr<H5File> file_;
  DatasetInfo info_;
  const SamplingModel& model_;
};

// A folder for a run's outputs: the given one (created if needed), or a fresh temporary one
// that is removed at the end, also when an error ends the run.
class ScratchFolder {
 public:
  // The usual non-copyable owner (as TorchFile): the destructor removes the folder once.
  explicit ScratchFolder(const std::string& dir);
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool owned_ = false;
};

}  // namespace dg
