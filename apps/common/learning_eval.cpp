#include "learning_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "data/audio_io.hpp"
#include "data/speech_feature.hpp"
#include "eval/signal.hpp"
#include "eval_dataset.hpp"
#include "jsonl.hpp"
#include "tensor/error.hpp"

namespace dg {

namespace fs = std::filesystem;

namespace {
constexpr int kEnergyChannel = 80;  // of the built-in 81-d speech feature
}  // namespace

LearningReport run_learning_eval(const SamplingModel& m, const std::string& dataset, const LearningRunOptions& o) {
  const EvalDataset data(dataset, m);
  const DatasetHeader& h = data.header();
  const DenoiserConfig& cfg = m.config();
  const bool builtin_audio = h.audio_dim == kSpeechFeatureDim && m.speech == SpeechSource::BuiltIn;

  LearningData d;
  d.emotions = cfg.styles;
  const std::vector<StoredClip> train = data.clips("train");
  std::vector<StoredClip> valid = data.clips("valid");
  DG_CHECK(!train.empty(), dataset, ": no training clips (the emotion classifier is fitted on them)");
  DG_CHECK(!valid.empty(), dataset, ": no held-out (split = valid) clips to sample");
  if (o.max_clips > 0 && static_cast<int64_t>(valid.size()) > o.max_clips) valid.resize(o.max_clips);
  int64_t train_frames = 0;
  for (const StoredClip& c : train) train_frames += c.frames;

  // Recorded motion.
  const int64_t max_frames = std::max<int64_t>(1, o.measure.max_pca_frames);
  const int pose_stride = static_cast<int>(std::max<int64_t>(1, (train_frames + max_frames - 1) / max_frames));
  for (const StoredClip& c : train) {
    MeasuredMotion mm = measure_motion(data.truth_bvh(c, o.settings), m.stats, o.measure, pose_stride);
    mm.emotion = data.emotion_of(c);
    d.train.push_back(std::move(mm));
  }
  int from_wave = 0;
  for (const StoredClip& c : valid) {
    MeasuredMotion mm = measure_motion(data.truth_bvh(c, o.settings), m.stats, o.measure);
    mm.emotion = data.emotion_of(c);
    d.valid.push_back(std::move(mm));
    const std::string wav = data.waveform(c);
    if (!wav.empty()) {
      const Audio a = load_speech(wav);
      d.envelopes.push_back(rms_envelope(a.samples, a.rate, h.fps, c.frames));
      ++from_wave;
    } else {
      DG_CHECK(builtin_audio, dataset, ": clip ", c.name, " has no waveform beside its source '", c.source,
               "' and its speech features are not the built-in 81-d feature, so its loudness is unknown");
      Shape shape;
      const std::vector<double> a = data.speech(c, &shape);
      std::vector<double> env(static_cast<size_t>(shape[0]));
      for (int64_t t = 0; t < shape[0]; ++t) env[t] = a[t * shape[1] + kEnergyChannel];
      d.envelopes.push_back(std::move(env));
    }
  }
  const int V = static_cast<int>(valid.size());
  d.envelope_source = from_wave == V ? "waveform rms" : from_wave == 0 ? "feature energy (dim 80)" : "mixed";

  // Samples: each held-out clip's stored speech in every emotion, the same seed per speech.
  ScratchFolder dir(o.out_dir);
  SampleSettings s = o.settings;
  s.audio_fps = h.fps;  // the stored speech is frame-aligned with the motion
  for (int c = 0; c < V; ++c) {
    const std::string speech = (fs::path(dir.path()) / (valid[c].name + ".speech.npy")).string();
    data.write_speech_npy(valid[c], speech);
    for (size_t e = 0; e < cfg.styles.size(); ++e) {
      SampleJob job;
      job.audio = speech;
      job.emotion = cfg.styles[e];
      job.seed = o.seed + static_cast<uint64_t>(c);
      job.out = (fs::path(dir.path()) / (valid[c].name + "_" + cfg.styles[e] + ".bvh")).string();
      const JobResult r = run_sample_job(m, job, s);
      if (s.progress) std::fprintf(stderr, "%s\n", job_summary(job, r, s).c_str());
      MeasuredMotion mm = measure_motion(read_bvh(job.out), m.stats, o.measure);
      mm.clip = c;
      mm.emotion = static_cast<int>(e);
      d.samples.push_back(std::move(mm));
    }
    fs::remove(speech);
  }
  return evaluate_learning(d, o.measure);
}

std::string format_learning_report(const LearningReport& r) {
  std::string out;
  char buf[128];
  for (const auto& [k, v] : r.figures) {
    std::snprintf(buf, sizeof buf, "%s=%.6g\n", k.c_str(), v);
    out += buf;
  }
  out += "envelope_source=" + r.envelope_source + "\n";
  for (size_t i = 0; i < r.confusion.size(); ++i) {
    out += "confusion." + r.emotions[i] + "=";
    for (size_t j = 0; j < r.confusion[i].size(); ++j) out += (j ? "," : "") + std::to_string(r.confusion[i][j]);
    out += "\n";
  }
  return out;
}

std::string learning_report_json(const LearningReport& r) {
  std::string out = "{";
  char buf[64];
  for (const auto& [k, v] : r.figures) {
    if (std::isfinite(v))
      std::snprintf(buf, sizeof buf, "%.9g", v);
    else
      std::snprintf(buf, sizeof buf, "null");
    out += json_escape(k) + ": " + buf + ", ";
  }
  out += "\"envelope_source\": " + json_escape(r.envelope_source) + ", \"confusion\": {\"emotions\": [";
  for (size_t i = 0; i < r.emotions.size(); ++i) out += (i ? ", " : "") + json_escape(r.emotions[i]);
  out += "], \"counts\": [";
  for (size_t i = 0; i < r.confusion.size(); ++i) {
    out += i ? ", [" : "[";
    for (size_t j = 0; j < r.confusion[i].size(); ++j) out += (j ? ", " : "") + std::to_string(r.confusion[i][j]);
    out += "]";
  }
  out += "]}}\n";
  return out;
}

}  // namespace dg
