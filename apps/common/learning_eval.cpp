#include "learning_eval.hpp"

#include <stdlib.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "data/audio_io.hpp"
#include "data/dataset_file.hpp"
#include "data/motion_inverse.hpp"
#include "data/speech_feature.hpp"
#include "eval/signal.hpp"
#include "jsonl.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

namespace dg {

namespace fs = std::filesystem;

namespace {

constexpr int kEnergyChannel = 80;  // of the built-in 81-d speech feature
constexpr int kUpsample = 3;        // 20 -> 60 fps, as dg-sample

// A folder that exists for the evaluation: the given one, or a fresh temporary one removed at
// the end (also when an error ends the run).
class WorkDir {
 public:
  explicit WorkDir(const std::string& out_dir) {
    if (!out_dir.empty()) {
      fs::create_directories(out_dir);
      path_ = out_dir;
      return;
    }
    std::string tmpl = (fs::temp_directory_path() / "dg-eval-XXXXXX").string();
    DG_CHECK(mkdtemp(tmpl.data()) != nullptr, "cannot create a temporary folder in ", fs::temp_directory_path().string());
    path_ = tmpl;
    owned_ = true;
  }
  ~WorkDir() {
    std::error_code ec;
    if (owned_) fs::remove_all(path_, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool owned_ = false;
};

struct StoredClip {
  std::string name, split, style, source;
  int64_t frames = 0;
};

StoredClip read_clip_attrs(const H5File& f, const std::string& name) {
  const std::string g = "/clips/" + name;
  DG_CHECK(f.exists(g), f.filename(), ":", g, ": the clip listed in /clip_names is missing");
  StoredClip c;
  c.name = name;
  c.split = f.attr_string(g, "split");
  c.style = f.attr_string(g, "style");
  c.source = f.has_attr(g, "source") ? f.attr_string(g, "source") : "";
  c.frames = f.attr_int(g, "frames");
  return c;
}

// The stored (frames, D) motion decoded to a BVH on the model's skeleton at 60 fps.
Bvh decode_truth(const H5File& f, const StoredClip& c, const SamplingModel& m, const DatasetHeader& h,
                 const SampleSettings& s) {
  Shape shape;
  MotionFeatures feat;
  feat.values = f.read_f64("/clips/" + c.name + "/motion", &shape);
  DG_CHECK(shape.ndim() == 2 && shape[1] == m.config().motion_dim, f.filename(), ":/clips/", c.name, "/motion",
           ": the motion is not (frames, ", m.config().motion_dim, ")");
  feat.frames = shape[0];
  feat.dim = static_cast<int>(shape[1]);
  feat.fps = h.fps;
  feat.dt = 1.0 / h.fps;
  InverseOptions inv;
  inv.smooth = false;  // the recording as it is
  inv.upsample = parse_upsample(s.upsample);
  inv.upsample_factor = kUpsample;
  Bvh bvh = features_to_bvh(feat, m.skeleton, inv);
  bvh.source = f.filename() + ":" + c.name;
  return bvh;
}

// The source's waveform, when it can be found beside the source BVH (as given, or relative to
// the dataset's folder).
std::string waveform_of(const StoredClip& c, const std::string& dataset) {
  if (c.source.size() < 4 || c.source.substr(c.source.size() - 4) != ".bvh") return "";
  fs::path wav = fs::path(c.source).replace_extension(".wav");
  if (fs::exists(wav)) return wav.string();
  if (wav.is_relative()) {
    const fs::path beside = fs::path(dataset).parent_path() / wav;
    if (fs::exists(beside)) return beside.string();
  }
  return "";
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

LearningReport run_learning_eval(const SamplingModel& m, const std::string& dataset, const LearningRunOptions& o) {
  DG_CHECK(fs::exists(dataset), dataset, ": no such dataset");
  H5File f(dataset, H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  const DatasetHeader& h = info.header;
  const DenoiserConfig& cfg = m.config();
  DG_CHECK(h.motion_dim == cfg.motion_dim, dataset, ": ", h.motion_dim, "-d motion, but ", m.path, " makes ",
           cfg.motion_dim, "-d");
  DG_CHECK(h.audio_dim == cfg.audio_dim, dataset, ": ", h.audio_dim, "-d speech features, but ", m.path, " takes ",
           cfg.audio_dim, "-d");
  DG_CHECK(std::abs(h.fps - 20) < 1e-9, dataset, ": stored at ", h.fps, " fps; the models work at 20");
  const bool builtin_audio = h.audio_dim == kSpeechFeatureDim && m.speech == SpeechSource::BuiltIn;

  LearningData d;
  d.emotions = cfg.styles;
  std::vector<StoredClip> train, valid;
  int64_t train_frames = 0;
  for (const std::string& name : info.clip_names) {
    StoredClip c = read_clip_attrs(f, name);
    if (c.split == "train") train.push_back(c), train_frames += c.frames;
    if (c.split == "valid") valid.push_back(c);
  }
  DG_CHECK(!train.empty(), dataset, ": no training clips (the emotion classifier is fitted on them)");
  DG_CHECK(!valid.empty(), dataset, ": no held-out (split = valid) clips to sample");
  if (o.max_clips > 0 && static_cast<int64_t>(valid.size()) > o.max_clips) valid.resize(o.max_clips);
  // The model's index of a clip's emotion (names compare case-insensitively); -1 if unknown.
  auto emotion_of = [&](const StoredClip& c) {
    for (size_t e = 0; e < cfg.styles.size(); ++e)
      if (lower(cfg.styles[e]) == lower(c.style)) return static_cast<int>(e);
    return -1;
  };

  // Recorded motion.
  const int pose_stride = static_cast<int>(std::max<int64_t>(1, (train_frames + o.measure.max_pca_frames - 1) /
                                                                    std::max<int64_t>(1, o.measure.max_pca_frames)));
  for (const StoredClip& c : train) {
    MeasuredMotion mm = measure_motion(decode_truth(f, c, m, h, o.settings), m.stats, o.measure, pose_stride);
    mm.emotion = emotion_of(c);
    d.train.push_back(std::move(mm));
  }
  int from_wave = 0;
  for (const StoredClip& c : valid) {
    MeasuredMotion mm = measure_motion(decode_truth(f, c, m, h, o.settings), m.stats, o.measure);
    mm.emotion = emotion_of(c);
    d.valid.push_back(std::move(mm));
    const std::string wav = waveform_of(c, dataset);
    if (!wav.empty()) {
      const Audio a = load_speech(wav);
      d.envelopes.push_back(rms_envelope(a.samples, a.rate, h.fps, c.frames));
      ++from_wave;
    } else {
      DG_CHECK(builtin_audio, dataset, ": clip ", c.name, " has no waveform beside its source '", c.source,
               "' and its speech features are not the built-in 81-d feature, so its loudness is unknown");
      Shape shape;
      const std::vector<double> a = f.read_f64("/clips/" + c.name + "/audio", &shape);
      std::vector<double> env(static_cast<size_t>(shape[0]));
      for (int64_t t = 0; t < shape[0]; ++t) env[t] = a[t * shape[1] + kEnergyChannel];
      d.envelopes.push_back(std::move(env));
    }
  }
  const int V = static_cast<int>(valid.size());
  d.envelope_source = from_wave == V ? "waveform rms" : from_wave == 0 ? "feature energy (dim 80)" : "mixed";

  // Samples: each held-out clip's stored speech in every emotion, the same seed per speech.
  WorkDir dir(o.out_dir);
  SampleSettings s = o.settings;
  s.audio_fps = h.fps;  // the stored speech is frame-aligned with the motion
  for (int c = 0; c < V; ++c) {
    const std::string speech = (fs::path(dir.path()) / (valid[c].name + ".speech.npy")).string();
    {
      Shape shape;
      const std::vector<double> a = f.read_f64("/clips/" + valid[c].name + "/audio", &shape);
      write_npy(speech, shape, a);
    }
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
