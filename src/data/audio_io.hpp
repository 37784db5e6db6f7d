// Speech input: reading any file libsndfile knows (wav, flac, ogg, ...), downmixing to mono,
// resampling with libsoxr, and writing wav for tests and the synthetic dataset.
// Samples are float in [-1, 1] (libsndfile scales integer formats).
#pragma once
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct Audio {
  std::vector<float> samples;  // (N,) mono
  int rate = 0;                // Hz
  double seconds() const { return rate > 0 ? double(samples.size()) / rate : 0.0; }
};

// Reads a sound file and averages its channels. An unreadable, empty or unsupported file is a
// dg::Error naming it.
Audio read_audio(const std::string& path);

// Band-limited resampling with libsoxr at its high-quality setting. Returns round(N·to/from)
// samples. from == to returns the input unchanged.
std::vector<float> resample(const std::vector<float>& samples, double from_rate, double to_rate);

// read_audio + resample to `rate` (16 kHz for every speech feature of the project). A file
// whose sample rate lies outside [kMinSpeechRate, kMaxSpeechRate] is an error naming the file:
// below it there is no speech to hear (and resampling 1 Hz to 16 kHz would take minutes), above
// it the header is more likely wrong than the recording.
constexpr int kMinSpeechRate = 4000, kMaxSpeechRate = 768000;
Audio load_speech(const std::string& path, int rate = 16000);

// 16-bit PCM wav, mono, written atomically. Samples are clipped to [-1, 1].
void write_wav(const std::string& path, const std::vector<float>& samples, int rate);

DG_NAMESPACE_END
