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

// The same windows for `windows` chunks, the speech padded with zeros (silence) to
// windows·64,000 samples: one window per 80-frame sampling clip.  -> (windows, 88, dim)
Tensor dsg_wavlm_windows_padded(const WavLM& model, std::vector<real> samples_16k, int64_t windows);

// Frame-aligned features from such windows (W, 88, dim): frame 80k + j is row 8 + j of window k
// (its own chunk, after the context), for frames ≤ 80·W.  -> (frames, dim)
Tensor frames_of_dsg_windows(const Tensor& windows, int64_t frames);
// The same from the speech: ⌈frames/80⌉ padded windows.  -> (frames, dim)
Tensor dsg_wavlm_frames(const WavLM& model, const std::vector<real>& samples_16k, int64_t frames);

// DSG's training cache (data_preprocessor.py): the window of 88 motion frames starting at frame
// s of a clip of `frames` frames reads the 70,400 samples from ⌊s/frames · N⌋ on (fewer at the
// end of the speech), and its WavLM frames are resampled to 88.  starts: first frames of the
// windows.  -> (starts.size(), 88, dim); a dg::Error when a window has too little speech.
Tensor dsg_wavlm_training_windows(const WavLM& model, const std::vector<real>& samples_16k, int64_t frames,
                                  const std::vector<int64_t>& starts);

DG_NAMESPACE_END
