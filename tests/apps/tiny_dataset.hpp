// A tiny dataset in the dg-prepare layout, written with DatasetWriter so the layout is the
// real one: smooth sinusoidal speech, motion that follows it with a style-dependent amplitude,
// and optional text features. The last clip is the valid split.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "data/dataset_file.hpp"
#include "tensor/h5.hpp"

namespace dgtest {

struct TinyDataset {
  int clips = 6;
  int64_t frames = 60, motion_dim = 12, audio_dim = 5, text_dim = 0;
  int64_t window = 22, stride = 4;
  std::vector<std::string> styles = {"A", "B", "C"};
};

inline void write_tiny_dataset(const std::string& path, const TinyDataset& o = {}) {
  dg::H5File f(path, dg::H5File::Mode::Create);
  dg::DatasetHeader h;
  h.windows = {o.window, o.stride};
  h.motion_dim = o.motion_dim;
  h.audio_dim = o.audio_dim;
  h.text_dim = o.text_dim;
  h.audio_feature = "zeggs-logmel81";
  h.styles = o.styles;
  dg::DatasetWriter w(f, h);
  const int64_t F = o.frames, D = o.motion_dim, A = o.audio_dim, V = o.text_dim;
  const int S = static_cast<int>(o.styles.size());
  for (int c = 0; c < o.clips; ++c) {
    dg::PreparedClip clip;
    clip.name = "clip" + std::to_string(c);
    clip.style_index = c % S;
    clip.style = o.styles[static_cast<size_t>(c % S)];
    clip.split = c < o.clips - 1 ? "train" : "valid";
    clip.motion.resize(F, D);
    clip.audio.resize(F, A);
    if (V > 0) clip.text.resize(F, V);
    for (int64_t t = 0; t < F; ++t) {
      for (int64_t a = 0; a < A; ++a) clip.audio(t, a) = std::sin(0.3 * t * (a + 1) + c);
      for (int64_t d = 0; d < D; ++d) clip.motion(t, d) = 10 + (1 + c % S) * std::sin(0.2 * t + d) + clip.audio(t, d % A);
      for (int64_t v = 0; v < V; ++v) clip.text(t, v) = 0.01 * t - v + c;
    }
    clip.skeleton.names = {"Hips", "Spine"};
    clip.skeleton.parents = {-1, 0};
    clip.skeleton.offsets = {dg::Vec3(0, 0, 0), dg::Vec3(0, 10, 0)};
    w.add(clip);
  }
  w.finish();
}

}  // namespace dgtest
