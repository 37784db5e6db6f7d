#include "nn/wavlm_windows.hpp"

#include <algorithm>
#include <cstring>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Tensor resample_linear_align_corners(const Tensor& x, int64_t frames) {
  DG_CHECK(x.ndim() == 2 && x.dim(0) > 0 && frames > 0, "resample: need a non-empty (T, C) input, got ", x.describe());
  const int64_t T = x.dim(0), C = x.dim(1);
  Tensor y = Tensor::empty(Shape{frames, C}, x.name());  // (frames, C)
  // PyTorch's source index for align_corners: m · (T − 1)/(frames − 1), in float32.
  const float step = frames > 1 ? static_cast<float>(T - 1) / static_cast<float>(frames - 1) : 0.f;
  for (int64_t m = 0; m < frames; ++m) {
    const float p = step * static_cast<float>(m);
    const int64_t i0 = std::min<int64_t>(static_cast<int64_t>(p), T - 1);
    const int64_t i1 = std::min<int64_t>(i0 + 1, T - 1);
    const real f = static_cast<real>(p - static_cast<float>(i0)), g = real(1) - f;
    const real* a = x.data() + i0 * C;
    const real* b = x.data() + i1 * C;
    real* o = y.data() + m * C;
    for (int64_t c = 0; c < C; ++c) o[c] = g * a[c] + f * b[c];
  }
  return y;
}

Tensor dsg_wavlm_windows(const WavLM& model, const std::vector<real>& s) {
  const int64_t n_frames = (static_cast<int64_t>(s.size()) * 20 / 16000) / 80 * 80;
  const int64_t windows = n_frames / 80;
  DG_CHECK(windows > 0, "DSG WavLM windows: ", s.size(), " samples (", double(s.size()) / 16000.0,
           " s) are shorter than one 4 s window");
  const int64_t D = model.config().encoder_embed_dim;
  Tensor out = Tensor::empty(Shape{windows, kDsgWindowFrames, D}, "wavlm_dsg_windows");  // (W, 88, D)
  std::vector<real> wav(static_cast<size_t>(kDsgWindowContext + kDsgWindowChunk));      // (70,400)
  for (int64_t w = 0; w < windows; ++w) {
    const int64_t start = w * kDsgWindowChunk;
    for (int64_t i = 0; i < kDsgWindowContext; ++i)
      wav[i] = w == 0 ? real(0) : s[static_cast<size_t>(start - kDsgWindowContext + i)];
    std::memcpy(wav.data() + kDsgWindowContext, s.data() + start, sizeof(real) * kDsgWindowChunk);
    const Tensor f = model.extract_features(wav.data(), static_cast<int64_t>(wav.size()));  // (219, D)
    const Tensor r = resample_linear_align_corners(f, kDsgWindowFrames);                   // (88, D)
    std::memcpy(out.data() + w * kDsgWindowFrames * D, r.data(), sizeof(real) * r.numel());
  }
  return out;
}

DG_NAMESPACE_END
