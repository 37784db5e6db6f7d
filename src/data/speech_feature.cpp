#include "data/speech_feature.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>

#include "data/loudness.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {

// librosa's Slaney mel scale: linear below 1 kHz (200/3 Hz per mel), logarithmic above.
constexpr double kMelLinearHz = 200.0 / 3.0, kMelLogStartHz = 1000.0;
const double kMelLogStep = std::log(6.4) / 27.0;

double hz_to_mel(double hz) {
  if (hz < kMelLogStartHz) return hz / kMelLinearHz;
  return kMelLogStartHz / kMelLinearHz + std::log(hz / kMelLogStartHz) / kMelLogStep;
}
double mel_to_hz(double mel) {
  const double log_start = kMelLogStartHz / kMelLinearHz;
  if (mel < log_start) return mel * kMelLinearHz;
  return kMelLogStartHz * std::exp(kMelLogStep * (mel - log_start));
}

// Symmetric Hann: 0.5 − 0.5·cos(2πn/(L−1)).
std::vector<double> symmetric_hann(int length) {
  std::vector<double> w(length);
  for (int n = 0; n < length; ++n) w[n] = 0.5 - 0.5 * std::cos(2.0 * M_PI * n / (length - 1));
  return w;
}

// numpy 'reflect' padding (the edge sample is not repeated).
int64_t reflect_index(int64_t i, int64_t n) {
  if (n == 1) return 0;
  const int64_t period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

void check_config(const std::vector<float>& samples, const SpeechFeatureConfig& cfg) {
  DG_CHECK(cfg.n_fft > 1 && cfg.n_fft % 2 == 0 && cfg.hop > 0, "speech feature: bad n_fft/hop ", cfg.n_fft, "/",
           cfg.hop);
  DG_CHECK(!samples.empty(), "speech feature: no samples");
}

// Frame t covers padded samples [t·hop, t·hop + n_fft), i.e. original [t·hop − n_fft/2, …).
void windowed_frame(const std::vector<float>& x, int64_t t, const SpeechFeatureConfig& cfg,
                    const std::vector<double>& window, std::vector<double>& out) {
  const int64_t n = x.size(), start = t * cfg.hop - cfg.n_fft / 2;
  if (start >= 0 && start + cfg.n_fft <= n) {  // interior frames: no padding involved
    for (int k = 0; k < cfg.n_fft; ++k) out[k] = window[k] * x[start + k];
    return;
  }
  for (int k = 0; k < cfg.n_fft; ++k) out[k] = window[k] * x[reflect_index(start + k, n)];
}

int64_t n_mel_frames(int64_t n_samples, int hop) { return (n_samples + hop - 1) / hop; }

}  // namespace

FeatureMatrix slaney_mel_filterbank(int rate, int n_fft, int n_mels, double fmin, double fmax) {
  DG_CHECK(n_mels > 0 && fmin >= 0 && fmax > fmin && fmax <= rate / 2.0, "mel filterbank: bad bands (", n_mels, ", ",
           fmin, "–", fmax, " Hz at ", rate, " Hz)");
  const int bins = n_fft / 2 + 1;
  std::vector<double> fft_hz(bins), mel_hz(n_mels + 2);
  for (int k = 0; k < bins; ++k) fft_hz[k] = double(rate) / 2.0 * k / (bins - 1);
  const double mlo = hz_to_mel(fmin), mhi = hz_to_mel(fmax);
  for (int i = 0; i < n_mels + 2; ++i) mel_hz[i] = mel_to_hz(mlo + (mhi - mlo) * i / (n_mels + 1));
  FeatureMatrix w = FeatureMatrix::Zero(n_mels, bins);  // (n_mels, bins)
  for (int i = 0; i < n_mels; ++i) {
    const double lower_width = mel_hz[i + 1] - mel_hz[i], upper_width = mel_hz[i + 2] - mel_hz[i + 1];
    const double slaney_norm = 2.0 / (mel_hz[i + 2] - mel_hz[i]);  // equal area per band
    for (int k = 0; k < bins; ++k) {
      const double rising = (fft_hz[k] - mel_hz[i]) / lower_width, falling = (mel_hz[i + 2] - fft_hz[k]) / upper_width;
      w(i, k) = std::max(0.0, std::min(rising, falling)) * slaney_norm;
    }
  }
  return w;
}

// Calls per_frame(t, mag) for frames [begin, end) with mag = |rfft(window · frame t)| / n_fft
// (bins values). One FFT plan per call: callers run it once per thread.
template <class PerFrame>
void for_each_spectrum(const std::vector<float>& samples, const SpeechFeatureConfig& cfg, const std::vector<double>& window,
                       int64_t begin, int64_t end, PerFrame&& per_frame) {
  const int bins = cfg.n_fft / 2 + 1;
  Eigen::FFT<double> fft;  // caches its plan
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> frame(cfg.n_fft), mag(bins);   // (n_fft,), (bins,)
  std::vector<std::complex<double>> spectrum(bins);  // (bins,)
  for (int64_t t = begin; t < end; ++t) {
    windowed_frame(samples, t, cfg, window, frame);
    fft.fwd(spectrum, frame);
    for (int k = 0; k < bins; ++k) {
      const double re = spectrum[k].real(), im = spectrum[k].imag();
      mag[k] = std::sqrt(re * re + im * im) / cfg.n_fft;
    }
    per_frame(t, mag.data());
  }
}

FeatureMatrix magnitude_spectrogram(const std::vector<float>& samples, const SpeechFeatureConfig& cfg) {
  check_config(samples, cfg);
  const int64_t frames = n_mel_frames(samples.size(), cfg.hop);
  const int bins = cfg.n_fft / 2 + 1;
  const std::vector<double> window = symmetric_hann(cfg.n_fft);
  FeatureMatrix mag(frames, bins);  // (T, bins)
  parallel_for(frames, int64_t(cfg.n_fft) * 40, [&](int64_t begin, int64_t end) {
    for_each_spectrum(samples, cfg, window, begin, end,
                      [&](int64_t t, const double* m) { std::copy(m, m + bins, &mag(t, 0)); });
  });
  return mag;
}

FeatureMatrix magnitude_spectrogram_naive(const std::vector<float>& samples, const SpeechFeatureConfig& cfg) {
  check_config(samples, cfg);
  const int64_t frames = n_mel_frames(samples.size(), cfg.hop);
  const int bins = cfg.n_fft / 2 + 1;
  const std::vector<double> window = symmetric_hann(cfg.n_fft);
  FeatureMatrix mag(frames, bins);
  std::vector<double> frame(cfg.n_fft);
  for (int64_t t = 0; t < frames; ++t) {
    windowed_frame(samples, t, cfg, window, frame);
    for (int k = 0; k < bins; ++k) {
      double re = 0, im = 0;
      for (int n = 0; n < cfg.n_fft; ++n) {
        const double phase = -2.0 * M_PI * double((int64_t(k) * n) % cfg.n_fft) / cfg.n_fft;
        re += frame[n] * std::cos(phase);
        im += frame[n] * std::sin(phase);
      }
      mag(t, k) = std::hypot(re, im) / cfg.n_fft;
    }
  }
  return mag;
}

FeatureMatrix zeggs_logmel(const std::vector<float>& samples, const SpeechFeatureConfig& cfg) {
  check_config(samples, cfg);
  const FeatureMatrix bank = slaney_mel_filterbank(cfg.rate, cfg.n_fft, cfg.n_mels, cfg.fmin, cfg.fmax);
  // Each band is non-zero over a few bins only: multiply over that range.
  std::vector<int> first(cfg.n_mels), last(cfg.n_mels);
  for (int i = 0; i < cfg.n_mels; ++i) {
    first[i] = bank.cols(), last[i] = -1;
    for (int k = 0; k < bank.cols(); ++k)
      if (bank(i, k) != 0) first[i] = std::min(first[i], k), last[i] = k;
  }
  const double floor_value = 1.25e-8, scale = -20.0 * std::log10(floor_value), offset = std::log(10.0) / 20.0;
  const std::vector<double> window = symmetric_hann(cfg.n_fft);
  const int64_t frames = n_mel_frames(samples.size(), cfg.hop);
  FeatureMatrix out(frames, cfg.n_mels);  // (T, n_mels); the spectrogram itself is never stored
  parallel_for(frames, int64_t(cfg.n_fft) * 40, [&](int64_t begin, int64_t end) {
    for_each_spectrum(samples, cfg, window, begin, end, [&](int64_t t, const double* mag) {
      for (int i = 0; i < cfg.n_mels; ++i) {
        double mel = 0;
        for (int k = first[i]; k <= last[i]; ++k) mel += bank(i, k) * mag[k];
        out(t, i) = std::log(std::max(mel, floor_value)) / scale + offset;
      }
    });
  });
  return out;
}

FeatureMatrix zeggs_speech_feature(const std::vector<float>& samples, double fps, int64_t n_frames,
                                   const SpeechFeatureConfig& cfg) {
  DG_CHECK(fps > 0 && n_frames >= 0, "speech feature: bad target rate ", fps, " fps / ", n_frames, " frames");
  std::vector<float> x = samples;  // (N,)
  if (cfg.loudness_normalise) {
    // pyloudnorm.normalize.loudness multiplies the float32 waveform by a float64 scalar, which
    // NumPy does in float32 (the scalar is cast down). Near-silent bands of the log-mel are
    // sensitive to that last bit, so do the same.
    const float gain = static_cast<float>(loudness_gain(bs1770_loudness_pyloudnorm(x, cfg.rate), cfg.loudness_lufs));
    for (float& s : x) s *= gain;
  }
  const FeatureMatrix logmel = zeggs_logmel(x, cfg);  // (T, 80)
  const int64_t T = logmel.rows();
  const int dims = cfg.n_mels + 1;
  FeatureMatrix mel(T, dims);  // (T, 81): log-mel + energy
  mel.leftCols(cfg.n_mels) = logmel;
  for (int64_t t = 0; t < T; ++t) mel(t, cfg.n_mels) = std::sqrt((2.0 * logmel.row(t).array()).exp().sum());

  // np.interp at (mel rate / fps)·k, clamped at the ends.
  const double mel_rate = double(cfg.rate) / cfg.hop;
  FeatureMatrix out(n_frames, dims);  // (n_frames, 81)
  for (int64_t k = 0; k < n_frames; ++k) {
    const double pos = mel_rate / fps * k;
    if (pos <= 0) {
      out.row(k) = mel.row(0);
    } else if (pos >= T - 1) {
      out.row(k) = mel.row(T - 1);
    } else {
      const int64_t i = static_cast<int64_t>(std::floor(pos));
      const double a = pos - i;
      out.row(k) = (1.0 - a) * mel.row(i) + a * mel.row(i + 1);
    }
  }
  return out;
}

int64_t frames_covered(int64_t n_samples, int rate, double fps) {
  DG_CHECK(rate > 0 && fps > 0 && std::isfinite(fps), "the sample rate (", rate, " Hz) and the frame rate (", fps,
           " fps) must be positive");
  return static_cast<int64_t>(std::floor(double(n_samples) * fps / rate + 1e-9));
}

DG_NAMESPACE_END
