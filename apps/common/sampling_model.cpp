#include "sampling_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "data/motion_features.hpp"
#include "sample_job.hpp"
#include "smoothing_limits.hpp"
#include "nn/checkpoint.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "train/emotion_seeds.hpp"

#include <yaml-cpp/yaml.h>

namespace dg {

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

NormStats read_motion_stats(const H5File& f) {
  for (const char* group : {"/stats/motion", "/stats"})
    if (f.is_dataset(std::string(group) + "/mean") && f.is_dataset(std::string(group) + "/std"))
      return read_norm_stats(f, group);
  DG_FAIL(f.filename(), ": no motion normalisation statistics (/stats/motion/mean and /std); this checkpoint "
          "cannot be turned into motion. Train it with dg-train on a dg-prepare dataset, which stores them.");
}
}  // namespace

int64_t SamplingModel::emotion_index(const std::string& name) const {
  const auto& styles = config().styles;
  for (size_t i = 0; i < styles.size(); ++i)
    if (lower(styles[i]) == lower(name)) return static_cast<int64_t>(i);
  std::string known;
  for (const auto& s : styles) known += (known.empty() ? "" : ", ") + s;
  DG_FAIL("unknown emotion '", name, "'; ", path, " knows: ", known);
}

namespace {

// The sample_* root attributes (dg-train's record of the config's sample section), checked as
// the command-line options are.
RecommendedSampling read_recommended_sampling(const H5File& f, const std::string& checkpoint) {
  RecommendedSampling r;
  if (f.has_attr("/", "sample_steps")) {
    r.steps = f.attr_int("/", "sample_steps");
    DG_CHECK(*r.steps >= 1, checkpoint, ": attribute sample_steps is ", *r.steps, ", not >= 1");
  }
  if (f.has_attr("/", "sample_eta")) {
    r.eta = f.attr_double("/", "sample_eta");
    DG_CHECK(std::isfinite(*r.eta) && *r.eta >= 0, checkpoint, ": attribute sample_eta is ", *r.eta, ", not >= 0");
  }
  if (f.has_attr("/", "sample_guidance")) {
    r.guidance = f.attr_double("/", "sample_guidance");
    DG_CHECK(std::isfinite(*r.guidance), checkpoint, ": attribute sample_guidance is not a finite number");
  }
  if (f.has_attr("/", "sample_guide_against")) {
    r.guide_against = f.attr_string("/", "sample_guide_against");
    DG_CHECK(parse_guide_against(*r.guide_against).has_value(), checkpoint, ": attribute sample_guide_against is '", *r.guide_against,
             "', not style+seed, style or silence");
  }
  if (f.has_attr("/", "sample_smooth_window")) {
    r.smooth_window = f.attr_int("/", "sample_smooth_window");
    const int64_t w = *r.smooth_window;
    DG_CHECK(w == 0 || valid_smooth_window(w), checkpoint, ": attribute sample_smooth_window is ", w,
             ", not 0 or an odd number in [3, ", kMaxSmoothWindow, "]");
  }
  if (f.has_attr("/", "sample_smooth_order")) {
    r.smooth_order = f.attr_int("/", "sample_smooth_order");
    DG_CHECK(*r.smooth_order >= 0 &&
                 (!r.smooth_window || *r.smooth_window == 0 || valid_smooth_order(*r.smooth_order, *r.smooth_window)),
             checkpoint, ": attribute sample_smooth_order ", *r.smooth_order, " does not fit its smoothing window");
  }
  return r;
}

}  // namespace

SamplingModel load_sampling_model(const std::string& checkpoint) {
  SamplingModel m;
  m.path = checkpoint;
  m.model = load_denoiser(checkpoint);
  m.model->eval();
  const DenoiserConfig& cfg = m.model->config();
  H5File f(checkpoint, H5File::Mode::Read);

  m.stats = read_motion_stats(f);
  DG_CHECK(m.stats.dim() == cfg.motion_dim, m.stats.source, ": the motion statistics have ", m.stats.dim(),
           " dimensions but the model's motion has ", cfg.motion_dim, " (model.motion_dim)");
  DG_CHECK(f.exists("/skeleton"), checkpoint, ": no /skeleton group; the skeleton the data was built from is "
           "needed to write BVH files (dg-train copies it from the dataset)");
  m.skeleton = read_skeleton(f, "/skeleton");
  m.skeleton.validate();
  const MotionLayout layout = MotionLayout::for_dim(cfg.motion_dim);
  DG_CHECK(layout.joints == m.skeleton.joints(), checkpoint, ": the skeleton has ", m.skeleton.joints(),
           " joints but the motion features are for ", layout.joints);

  if (f.has_attr("/", "audio_feature")) m.audio_feature = f.attr_string("/", "audio_feature");
  if (f.has_attr("/", "wavlm_sha256")) m.wavlm_sha256 = f.attr_string("/", "wavlm_sha256");
  if (f.has_attr("/", "wavlm_file")) m.wavlm_file = f.attr_string("/", "wavlm_file");
  if (f.has_attr("/", "wavlm_mode")) {
    m.wavlm_mode = f.attr_string("/", "wavlm_mode");
    DG_CHECK(m.wavlm_mode == "dsg-windows" || m.wavlm_mode == "whole", checkpoint, ": unknown wavlm_mode '", m.wavlm_mode,
             "' (expected dsg-windows or whole)");
  }
  const std::string kind = lower(m.audio_feature);
  if (kind == "zeggs" || kind == "zeggs-logmel81" || kind == "builtin")
    m.speech = SpeechSource::BuiltIn;
  else if (kind == "wavlm" || kind == "precomputed" || kind == "npy")
    m.speech = SpeechSource::Precomputed;
  else if (kind.empty())
    m.speech = cfg.audio_dim == 81 ? SpeechSource::BuiltIn : SpeechSource::Precomputed;
  else
    DG_FAIL(checkpoint, ": unknown audio_feature '", m.audio_feature, "'");
  const std::string norm = f.has_attr("/", "audio_normalization") ? f.attr_string("/", "audio_normalization") : "none";
  if (norm == "zscore") {
    DG_CHECK(f.is_dataset("/stats/audio/mean") && f.is_dataset("/stats/audio/std"), checkpoint,
             ": the model takes normalised speech features but /stats/audio is missing");
    m.audio_stats = read_norm_stats(f, "/stats/audio");
    DG_CHECK(m.audio_stats.dim() == cfg.audio_dim, checkpoint, ": /stats/audio has ", m.audio_stats.dim(),
             " dimensions but the model takes ", cfg.audio_dim, "-d speech input");
  } else {
    DG_CHECK(norm == "none", checkpoint, ": unknown audio_normalization '", norm, "' (expected none or zscore)");
  }
  m.diffusion = read_diffusion_spec(f);
  m.schedule = m.diffusion.make();
  if (f.has_attr("/", "dataset_config")) {
    // dg-prepare's record of the build (apps/dg-prepare/dataset.cpp); only read for defaults.
    try {
      const YAML::Node c = YAML::Load(f.attr_string("/", "dataset_config"));
      if (c["audio_feature"] && c["audio_feature"]["fps"]) m.audio_fps = c["audio_feature"]["fps"].as<double>();
      if (c["text"] && c["text"]["word_vectors"] && c["text"]["word_vectors"].as<std::string>() != "none")
        m.word_vectors = c["text"]["word_vectors"].as<std::string>();
    } catch (const YAML::Exception&) {
      // An unreadable record only loses the defaults; the options still work.
    }
  }
  if (f.is_dataset(kEmotionSeedsPath)) {
    m.emotion_seeds = f.read(kEmotionSeedsPath);  // (S, N, D)
    DG_CHECK(m.emotion_seeds.shape() == Shape({cfg.style_dim(), cfg.n_seed, cfg.motion_dim}), checkpoint, ":",
             kEmotionSeedsPath, " is ", m.emotion_seeds.describe(), " but the model needs (", cfg.style_dim(), ", ",
             cfg.n_seed, ", ", cfg.motion_dim, ")");
    for (int64_t i = 0; i < m.emotion_seeds.numel(); ++i)
      DG_CHECK(std::isfinite(m.emotion_seeds.data()[i]), checkpoint, ":", kEmotionSeedsPath, " holds a non-finite value");
  }
  m.recommended = read_recommended_sampling(f, checkpoint);
  if (m.speech == SpeechSource::BuiltIn)
    DG_CHECK(cfg.audio_dim == 81, checkpoint, ": audio_feature '", m.audio_feature, "' is the built-in 81-d feature, "
             "but the model takes ", cfg.audio_dim, "-d speech input");
  return m;
}

}  // namespace dg
