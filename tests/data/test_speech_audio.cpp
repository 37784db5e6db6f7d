// Speech input: reading, downmixing, resampling, loudness.
#include <catch2/catch.hpp>
#include <fstream>
#include <iomanip>

#include "data/audio_io.hpp"
#include "data/loudness.hpp"
#include "data/table_csv.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"

using namespace dg;
using dg_test::scratch_dir;

TEST_CASE("audio: wav, flac and ogg are read and stereo is averaged to mono", "[audio]") {
  const auto dir = scratch_dir("audio_formats");
  const int rate = 22050;
  std::vector<float> left = dg_test::sine(440, 0.5, rate, 0.5), right = dg_test::sine(220, 0.5, rate, 0.25);
  std::vector<float> stereo(left.size() * 2);  // (N, 2) interleaved
  for (size_t i = 0; i < left.size(); ++i) stereo[2 * i] = left[i], stereo[2 * i + 1] = right[i];
  struct Case {
    const char* name;
    int format;
    double tolerance;
  } cases[] = {{"a.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 1e-7},
               {"a.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_24, 1e-6},
               {"a.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 0.05}};
  for (const Case& c : cases) {
    const std::string path = (dir / c.name).string();
    dg_test::write_sound(path, stereo, 2, rate, c.format);
    Audio a = read_audio(path);
    INFO(c.name);
    REQUIRE(a.rate == rate);
    REQUIRE(a.samples.size() == left.size());
    double err = 0;
    for (size_t i = 0; i < left.size(); ++i) err = std::max(err, std::abs(a.samples[i] - 0.5 * (left[i] + right[i])));
    CHECK(err < c.tolerance);
  }
}

TEST_CASE("audio: unreadable, empty and missing files are errors naming the file", "[audio]") {
  const auto dir = scratch_dir("audio_errors");
  const std::string junk = (dir / "junk.wav").string();
  std::ofstream(junk) << "this is not a RIFF file";
  CHECK_THROWS_WITH(read_audio(junk), Catch::Contains("junk.wav"));
  CHECK_THROWS_WITH(read_audio((dir / "missing.flac").string()), Catch::Contains("missing.flac"));
  const std::string empty = (dir / "empty.wav").string();
  dg_test::write_sound(empty, {}, 1, 16000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  CHECK_THROWS_WITH(read_audio(empty), Catch::Contains("empty.wav") && Catch::Contains("no samples"));
}

TEST_CASE("audio: load_speech refuses sample rates no speech has, naming the file and the rate", "[audio]") {
  const auto dir = scratch_dir("audio_rates");
  const std::vector<float> x = dg_test::sine(50, 0.5, 8000, 0.5);
  for (const int bad : {1, 100, 3999, 1000000}) {
    const std::string path = (dir / ("r" + std::to_string(bad) + ".wav")).string();
    dg_test::write_sound(path, x, 1, bad, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
    REQUIRE(read_audio(path).rate == bad);  // the file itself is readable
    CHECK_THROWS_WITH(load_speech(path), Catch::Contains(path) && Catch::Contains("sample rate " + std::to_string(bad) + " Hz"));
  }
  const std::string low = (dir / "r4000.wav").string();  // the lowest accepted: upsampled to 16 kHz
  dg_test::write_sound(low, x, 1, 4000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  const Audio a = load_speech(low);
  CHECK(a.rate == 16000);
  CHECK(a.samples.size() == 4 * x.size());
}

TEST_CASE("audio: write_wav round trip at 16-bit precision", "[audio]") {
  const auto dir = scratch_dir("audio_wav");
  std::vector<float> x = dg_test::sine(300, 0.25, 16000, 0.8);
  x.push_back(1.7f);  // clipped, not wrapped
  write_wav((dir / "x.wav").string(), x, 16000);
  Audio a = read_audio((dir / "x.wav").string());
  REQUIRE(a.rate == 16000);
  REQUIRE(a.samples.size() == x.size());
  for (size_t i = 0; i + 1 < x.size(); ++i) REQUIRE(std::abs(a.samples[i] - x[i]) < 1.0 / 32768 + 1e-6);
  CHECK(a.samples.back() > 0.99f);
}

TEST_CASE("audio: soxr resampling keeps length, frequency and amplitude", "[audio]") {
  const int from = 44100, to = 16000;
  std::vector<float> x = dg_test::sine(1000, 1.0, from, 0.5);
  std::vector<float> y = resample(x, from, to);
  REQUIRE(y.size() == 16000);
  // Away from the edges the output is the 1 kHz sine sampled at 16 kHz (up to a constant delay
  // of zero for soxr's linear-phase filter).
  double err = 0;
  for (size_t i = 1000; i < 15000; ++i) err = std::max(err, std::abs(y[i] - 0.5 * std::sin(2 * M_PI * 1000.0 * i / to)));
  CHECK(err < 1e-3);
  CHECK(resample(x, from, from) == x);
  CHECK_THROWS_AS(resample(x, 0, to), Error);
}

TEST_CASE("audio: load_speech resamples the real 24 kHz TTS file to 16 kHz", "[audio]") {
  if (dg_test::fixtures_missing("speech/tts.wav")) return;
  Audio raw = read_audio(dg_test::fixture("speech/tts.wav"));
  REQUIRE(raw.rate == 24000);
  Audio a = load_speech(dg_test::fixture("speech/tts.wav"));
  REQUIRE(a.rate == 16000);
  CHECK(std::abs(double(a.samples.size()) - raw.samples.size() * 2.0 / 3.0) <= 1.0);
  CHECK(std::abs(a.seconds() - 9.26) < 0.01);
}

TEST_CASE("loudness: pyloudnorm's BS.1770 reproduces the ZeroEGGS fixture value", "[audio]") {
  if (dg_test::fixtures_missing("golden/zeggs_pipeline/audio_synth_input_f32.csv")) return;
  FeatureMatrix m = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/audio_synth_input_f32.csv"));
  std::vector<float> x(m.data(), m.data() + m.size());
  const double reference = -13.154913575923116;
  const double ours = bs1770_loudness_pyloudnorm(x, 16000);
  // The reference sums each block's squares in float32 (numpy pairwise); we sum in double.
  CHECK(std::abs(ours - reference) < 1e-6);
  // libebur128 designs the K-weighting from the analog prototype; at 16 kHz it differs from
  // the RBJ biquads designed at 16 kHz, so it does not reproduce the value to high precision.
  const double ebu = ebur128_integrated_loudness(x, 16000);
  WARN(std::setprecision(15) << "BS.1770 of audio_synth_input_f32: pyloudnorm-style " << ours << " LUFS, libebur128 " << ebu
                                                             << " LUFS (reference " << reference << ")");
  CHECK(std::abs(ebu - reference) < 0.2);
}

TEST_CASE("loudness: one static gain brings speech to -23 LUFS and silence gets no gain", "[audio]") {
  std::vector<float> x = dg_test::sine(500, 3.0, 16000, 0.05);
  for (size_t i = 16000; i < 24000; ++i) x[i] = 0;  // a pause: the gate removes it
  const double before = ebur128_integrated_loudness(x, 16000);
  std::vector<float> y = x;
  const double gain = normalize_loudness_ebur128(y, 16000, -23.0);
  CHECK(std::abs(ebur128_integrated_loudness(y, 16000) + 23.0) < 0.01);
  CHECK(gain == Approx(std::pow(10.0, (-23.0 - before) / 20.0)));
  for (size_t i = 0; i < x.size(); i += 997) REQUIRE(y[i] == Approx(x[i] * gain).margin(1e-7));
  std::vector<float> silence(16000, 0.0f);
  CHECK(normalize_loudness_ebur128(silence, 16000) == 1.0);
  CHECK(std::isinf(bs1770_loudness_pyloudnorm(silence, 16000)));
  CHECK_THROWS_AS(ebur128_integrated_loudness(std::vector<float>(100), 16000), Error);
}
