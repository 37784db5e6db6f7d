// Inputs for the dg-sample tests, made on the spot so the tests need no trained model: a tiny
// denoiser at the real motion width (1141 = the 75-joint ZeroEGGS skeleton) and the built-in
// 81-d speech input, saved with the statistics, skeleton and speech-feature attribute a dg-train
// checkpoint carries; and speech files of any length.
#pragma once
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "common/test_configs.hpp"
#include "data/audio_io.hpp"
#include "data/motion_features.hpp"
#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"
#include "nn/checkpoint.hpp"

namespace dgtest {

inline std::string scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(DG_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The ZeroEGGS feature widths and the six emotions at the real clip layout.
inline dg::DenoiserConfig tiny_sampling_config() { return dgtest::small_clip_config(dg::kZeggsMotionDim, 81); }

// A skeleton with plausible bone lengths and statistics whose mean is its rest pose, so that
// the decoded motion is a valid pose near rest whatever the random model outputs.
struct SamplingFixture {
  dg::Skeleton skeleton;
  dg::NormStats stats;
};

inline SamplingFixture make_sampling_fixture() {
  std::vector<dg::Vec3> offsets(dg::kZeggsJoints);
  for (int j = 0; j < dg::kZeggsJoints; ++j) offsets[j] = dg::Vec3(0.5 * (j % 3) - 0.5, j == 0 ? 90.0 : 8.0, 0.2 * (j % 2));
  SamplingFixture f;
  f.skeleton = dg::zeggs_skeleton(offsets);
  const dg::MotionLayout L;
  f.stats.mean.assign(L.dim(), 0.0);
  f.stats.std.assign(L.dim(), 0.05);
  f.stats.mean[L.root_rot] = 1;  // identity yaw (w, x, y, z)
  for (int j = 0; j < L.joints; ++j) {
    for (int a = 0; a < 3; ++a) f.stats.mean[L.local_pos + 3 * j + a] = offsets[j][a];
    f.stats.mean[L.rot6d() + 6 * j + 0] = 1;  // identity rotation: columns (1,0,0), (0,1,0)
    f.stats.mean[L.rot6d() + 6 * j + 4] = 1;
  }
  return f;
}

// with_stats = false writes a checkpoint that lacks them (an error case).
// text_dim > 0 gives a model with the DeepGesture text path.
// `extra` adds or replaces attributes (e.g. a precomputed speech feature and its dataset_config).
inline void write_sampling_checkpoint(const std::string& path, bool with_stats = true, uint64_t seed = 5,
                                      int64_t text_dim = 0, const std::function<void(dg::H5File&)>& extra = {}) {
  dg::Generator init(seed);
  dg::DenoiserConfig cfg = tiny_sampling_config();
  cfg.text_dim = text_dim;
  dg::Denoiser model(cfg, init);
  const SamplingFixture fx = make_sampling_fixture();
  dg::save_checkpoint(path, model, nullptr, nullptr, [&](dg::H5File& f) {
    f.set_attr("/", "audio_feature", std::string("zeggs-logmel81"));
    if (with_stats) dg::write_norm_stats(f, "/stats/motion", fx.stats);
    dg::write_skeleton(f, "/skeleton", fx.skeleton);
    if (extra) extra(f);
  });
}

// Speech-like audio: a pitched tone with a syllable-rate envelope, `seconds` long at `rate`.
inline void write_speech(const std::string& path, double seconds, int rate = 16000) {
  const int64_t n = static_cast<int64_t>(std::llround(seconds * rate));
  std::vector<float> s(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const double t = double(i) / rate;
    s[i] = static_cast<float>(0.3 * (0.5 + 0.5 * std::sin(2 * M_PI * 3.5 * t)) * std::sin(2 * M_PI * 180 * t));
  }
  dg::write_wav(path, s, rate);
}

}  // namespace dgtest
