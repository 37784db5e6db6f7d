#include "data/audio_io.hpp"

#include <sndfile.h>
#include <soxr.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"
#include "tensor/memory_limit.hpp"

DG_NAMESPACE_BEGIN

namespace {
struct SndCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndHandle = std::unique_ptr<SNDFILE, SndCloser>;
}  // namespace

Audio read_audio(const std::string& path) {
  SF_INFO info{};
  SndHandle file(sf_open(path.c_str(), SFM_READ, &info));
  DG_CHECK(file, "cannot read audio file '", path, "': ", sf_strerror(nullptr));
  DG_CHECK(info.channels >= 1 && info.samplerate > 0, "audio file '", path, "': invalid header (",
           info.channels, " channels, ", info.samplerate, " Hz)");
  DG_CHECK(info.frames > 0, "audio file '", path, "' has no samples");
  const int64_t channels = info.channels;
  check_fits_in_memory(checked_bytes(static_cast<uint64_t>(info.frames), checked_bytes(static_cast<uint64_t>(channels) + 1, 4)),
                       "audio file '" + path + "' (" + std::to_string(info.frames) + " frames of " +
                           std::to_string(channels) + " channels)");
  std::vector<float> interleaved(static_cast<size_t>(info.frames * channels));  // (N, C)
  const sf_count_t got = sf_readf_float(file.get(), interleaved.data(), info.frames);
  DG_CHECK(got == info.frames, "audio file '", path, "' is truncated: read ", got, " of ", info.frames,
           " frames (", sf_strerror(file.get()), ")");
  Audio a;
  a.rate = info.samplerate;
  a.samples.resize(static_cast<size_t>(info.frames));  // (N,)
  for (int64_t i = 0; i < info.frames; ++i) {
    double sum = 0;
    for (int64_t c = 0; c < channels; ++c) sum += interleaved[i * channels + c];
    a.samples[i] = static_cast<float>(sum / channels);
  }
  for (size_t i = 0; i < a.samples.size(); ++i)
    DG_CHECK(std::isfinite(a.samples[i]), "audio file '", path, "': sample ", i, " (", double(i) / a.rate,
             " s) is NaN or infinite");
  return a;
}

std::vector<float> resample(const std::vector<float>& samples, double from_rate, double to_rate) {
  DG_CHECK(from_rate > 0 && to_rate > 0, "resample: rates must be positive (", from_rate, " -> ", to_rate, ")");
  if (from_rate == to_rate || samples.empty()) return samples;
  const size_t out_len = static_cast<size_t>(std::llround(double(samples.size()) * to_rate / from_rate));
  std::vector<float> out(out_len + 16);  // soxr may ask for a little slack
  soxr_quality_spec_t quality = soxr_quality_spec(SOXR_HQ, 0);
  soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
  size_t done = 0;
  soxr_error_t err = soxr_oneshot(from_rate, to_rate, 1, samples.data(), samples.size(), nullptr, out.data(),
                                  out.size(), &done, &io, &quality, nullptr);
  DG_CHECK(!err, "resample ", from_rate, " -> ", to_rate, " Hz failed: ", err);
  out.resize(std::min(done, out_len));
  out.resize(out_len, 0.0f);
  return out;
}

Audio load_speech(const std::string& path, int rate) {
  Audio a = read_audio(path);
  DG_CHECK(a.rate >= kMinSpeechRate && a.rate <= kMaxSpeechRate, "audio file '", path, "': sample rate ", a.rate,
           " Hz is not one of speech (expected ", kMinSpeechRate, " to ", kMaxSpeechRate, " Hz; ", rate, " Hz is used)");
  if (a.rate != rate) {
    try {
      a.samples = resample(a.samples, a.rate, rate);
    } catch (const Error& e) {
      DG_FAIL("audio file '", path, "': ", e.what());
    }
    a.rate = rate;
  }
  return a;
}

void write_wav(const std::string& path, const std::vector<float>& samples, int rate) {
  DG_CHECK(rate > 0, "write_wav '", path, "': rate must be positive");
  write_atomically(path, [&](const std::string& tmp) {
    SF_INFO info{};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SndHandle file(sf_open(tmp.c_str(), SFM_WRITE, &info));
    DG_CHECK(file, "cannot write audio file '", path, "': ", sf_strerror(nullptr));
    // Clip explicitly: libsndfile would wrap out-of-range floats otherwise.
    sf_command(file.get(), SFC_SET_CLIPPING, nullptr, SF_TRUE);
    const sf_count_t n = static_cast<sf_count_t>(samples.size());
    DG_CHECK(sf_writef_float(file.get(), samples.data(), n) == n, "writing '", path, "' failed: ",
             sf_strerror(file.get()), " (is the disk full?)");
    // sf_close writes the final header sizes: a failure there leaves a torn file.
    DG_CHECK(sf_close(file.release()) == 0, "writing '", path, "' failed when closing it (is the disk full?)");
  });
}

DG_NAMESPACE_END
