// The built-in speech feature: ZeroEGGS' 80 log-mel bands + energy (81 values per frame),
// brought to the motion frame rate. SPEC §7 gives the exact definition:
//   symmetric Hann(800), hop 200 (80 frames/s at 16 kHz), reflect padding of 400 on both sides,
//   T = ceil(N/200) frames, |rfft|/800, Slaney mel filterbank (80 bands, 20–7600 Hz),
//   feat = ln(max(mel, 1.25e-8))/158.0618 + ln(10)/20,  energy = sqrt(Σ_k exp(2·feat_k)),
//   then linear interpolation at mel-frame positions (80/fps)·k for motion frame k.
// ZeroEGGS normalises the waveform to −20 LUFS (pyloudnorm's BS.1770) before all this.
#pragma once
#include <cstdint>
#include <vector>

#include "data/feature_matrix.hpp"

DG_NAMESPACE_BEGIN

struct SpeechFeatureConfig {
  int rate = 16000;
  int n_fft = 800;  // also the window length
  int hop = 200;
  int n_mels = 80;
  double fmin = 20.0, fmax = 7600.0;
  bool loudness_normalise = true;  // ZeroEGGS: −20 LUFS before the feature
  double loudness_lufs = -20.0;
};

constexpr int kSpeechFeatureDim = 81;

// Slaney-style mel filterbank (librosa.filters.mel with htk=False, norm='slaney').
// (n_mels, n_fft/2 + 1)
FeatureMatrix slaney_mel_filterbank(int rate, int n_fft, int n_mels, double fmin, double fmax);

// |rfft(frame · window)| / n_fft for every hop: (T, n_fft/2 + 1), T = ceil(N / hop).
FeatureMatrix magnitude_spectrogram(const std::vector<float>& samples, const SpeechFeatureConfig& cfg);
// The same by the DFT definition (O(n_fft²) per frame): the reference the FFT path is tested against.
FeatureMatrix magnitude_spectrogram_naive(const std::vector<float>& samples, const SpeechFeatureConfig& cfg);

// The scaled log-mel of ZeroEGGS at the mel rate, no loudness normalisation: (T, n_mels).
FeatureMatrix zeggs_logmel(const std::vector<float>& samples, const SpeechFeatureConfig& cfg = {});

// The 81-d feature at `fps` for n_frames motion frames (normalising loudness first when the
// config says so): (n_frames, 81). `samples` must be at cfg.rate.
FeatureMatrix zeggs_speech_feature(const std::vector<float>& samples, double fps, int64_t n_frames,
                                   const SpeechFeatureConfig& cfg = {});

// The number of frames at `fps` that N samples at `rate` cover: floor(N·fps/rate).
int64_t frames_covered(int64_t n_samples, int rate, double fps);

DG_NAMESPACE_END
