// `dg-eval learning` as a function: sample every held-out clip's stored speech in every emotion
// of a model, decode to BVH exactly as dg-sample does, and measure the BVHs against the
// dataset's recordings (eval/learning.hpp says what is measured). Tests call it directly.
//
// Ground truth is each clip's stored motion decoded with the same upsampling but without the
// smoothing (the data as recorded). The speech loudness envelope comes from the clip's waveform
// when the dataset's `source` (a .bvh) has a .wav beside it (RMS per 20 fps frame), else from
// the built-in 81-d feature's energy channel (dim 80); the report says which.
#pragma once
#include <cstdint>
#include <string>

#include "eval/learning.hpp"
#include "sample_job.hpp"
#include "sampling_model.hpp"

namespace dg {

struct LearningRunOptions {
  SampleSettings settings;  // the sampler and decoding, dg-sample's defaults
  uint64_t seed = 0;        // held-out clip c is sampled with seed + c, in every emotion
  std::string out_dir;      // the sampled BVHs (<clip>_<emotion>.bvh); "" = a temporary folder, removed
  int64_t max_clips = 0;    // 0 = every held-out clip; else the first max_clips
  LearningOptions measure;
};

// Bad input (not a dataset, widths or emotions that do not match the model, no held-out clips)
// is a dg::Error naming the file.
LearningReport run_learning_eval(const SamplingModel& model, const std::string& dataset,
                                 const LearningRunOptions& options);

// "key=value" lines: the figures, envelope_source, then confusion.<asked>=<counts by predicted>.
std::string format_learning_report(const LearningReport& report);
// One JSON object: the figures, "envelope_source", and
// "confusion": {"emotions": [...], "counts": [[...], ...]} (rows: asked, columns: predicted).
std::string learning_report_json(const LearningReport& report);

}  // namespace dg
