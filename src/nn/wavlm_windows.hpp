// How DiffuseStyleGesture calls WavLM (docs/wavlm.md): never on a whole file, but per 4.4 s
// window of 70,400 samples (6,400 samples of left context, zeros before the first, then a
// 64,000-sample chunk), each window's 219 frames linearly resampled (align_corners) to the 88
// motion frames of one denoiser window.
#pragma once
#include <vector>

#include "nn/wavlm.hpp"

DG_NAMESPACE_BEGIN

inline constexpr int64_t kDsgWindowChunk = 64000;   // samples a window advances (80 frames at 20 fps)
inline constexpr int64_t kDsgWindowContext = 6400;  // left context (8 frames)
inline constexpr int64_t kDsgWindowFrames = 88;

// F.interpolate(x (T, C) over time, size=frames, mode='linear', align_corners=True) -> (frames, C).
Tensor resample_linear_align_corners(const Tensor& x, int64_t frames);

// DSG's inference windows: the speech cut to a whole number of 80-frame (64,000-sample) chunks
// (n_frames = ⌊len·20/16000⌋ rounded down to a multiple of 80), window w = the last 6,400
// samples of chunk w−1 (zeros for w = 0) + chunk w -> (windows, 88, dim). A dg::Error when the
// speech is shorter than one chunk (4 s).
Tensor dsg_wavlm_windows(const WavLM& model, const std::vector<real>& samples_16k);

DG_NAMESPACE_END
