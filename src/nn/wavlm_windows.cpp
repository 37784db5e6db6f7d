#include "nn/wavlm_windows.hpp"

#include <algorithm>
#include <cmath>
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

Tensor dsg_wavlm_windows_padded(const WavLM& model, std::vector<real> s, int64_t windows) {
  DG_CHECK(windows >= 1, "DSG WavLM windows: at least one window is needed, got ", windows);
  s.resize(static_cast<size_t>(windows * kDsgWindowChunk), real(0));
  return dsg_wavlm_windows(model, s);
}

Tensor frames_of_dsg_windows(const Tensor& w, int64_t frames) {
  const int64_t stride = kDsgWindowChunk * 20 / 16000, skip = kDsgWindowFrames - stride;  // 80, 8
  DG_CHECK(w.ndim() == 3 && w.dim(1) == kDsgWindowFrames && frames >= 0 && frames <= w.dim(0) * stride,
           "DSG WavLM windows ", w.describe(), " do not cover ", frames, " frames");
  const int64_t D = w.dim(2);
  Tensor out = Tensor::empty(Shape{frames, D}, "wavlm_dsg_frames");  // (frames, D)
  for (int64_t f = 0; f < frames; ++f)
    std::memcpy(out.data() + f * D, w.data() + ((f / stride) * kDsgWindowFrames + skip + f % stride) * D,
                sizeof(real) * D);
  return out;
}

Tensor dsg_wavlm_frames(const WavLM& model, const std::vector<real>& s, int64_t frames) {
  const int64_t stride = kDsgWindowChunk * 20 / 16000;  // 80 frames a window advances
  return frames_of_dsg_windows(dsg_wavlm_windows_padded(model, s, std::max<int64_t>(1, (frames + stride - 1) / stride)),
                               frames);
}

Tensor dsg_wavlm_training_windows(const WavLM& model, const std::vector<real>& s, int64_t frames,
                                  const std::vector<int64_t>& starts) {
  DG_CHECK(frames > 0, "DSG WavLM training windows: the clip has no frames");
  const int64_t N = static_cast<int64_t>(s.size()), span = kDsgWindowContext + kDsgWindowChunk;
  const int64_t D = model.config().encoder_embed_dim;
  Tensor out = Tensor::empty(Shape{static_cast<int64_t>(starts.size()), kDsgWindowFrames, D}, "wavlm_train_windows");
  for (size_t k = 0; k < starts.size(); ++k) {
    // floor(start / len(poses) · len(wav)), as DSG computes it in double.
    const int64_t a0 = static_cast<int64_t>(std::floor(double(starts[k]) / double(frames) * double(N)));
    const int64_t n = std::min(span, N - a0);
    DG_CHECK(n > 0 && model.config().frames_for(n) > 0, "the window from motion frame ", starts[k], " has ",
             std::max<int64_t>(n, 0), " samples of speech, too few for WavLM (the speech is ", double(N) / 16000.0,
             " s for ", frames, " motion frames)");
    const Tensor f = model.extract_features(s.data() + a0, n);        // (T, D), T = 219 for a full window
    const Tensor r = resample_linear_align_corners(f, kDsgWindowFrames);  // (88, D)
    std::memcpy(out.data() + static_cast<int64_t>(k) * kDsgWindowFrames * D, r.data(), sizeof(real) * r.numel());
  }
  return out;
}

DG_NAMESPACE_END
