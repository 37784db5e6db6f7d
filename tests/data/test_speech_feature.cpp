// The built-in 81-d ZeroEGGS speech feature against the reference pipeline's values.
#include "data/speech_feature.hpp"

#include <catch2/catch.hpp>

#include "data/table_csv.hpp"
#include "speech_test_util.hpp"

using namespace dg;

namespace {
std::vector<float> synth_input() {
  FeatureMatrix m = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/audio_synth_input_f32.csv"));
  return std::vector<float>(m.data(), m.data() + m.size());
}
const char* kSynth = "golden/zeggs_pipeline/audio_synth_input_f32.csv";
}  // namespace

TEST_CASE("speech feature: the FFT spectrogram equals the DFT definition", "[audio]") {
  std::vector<float> x = dg_test::sine(733, 0.1, 16000, 0.3);
  for (size_t i = 0; i < x.size(); ++i) x[i] += 0.1f * float((i * 7919) % 13) / 13.0f;
  SpeechFeatureConfig cfg;
  FeatureMatrix fast = magnitude_spectrogram(x, cfg), naive = magnitude_spectrogram_naive(x, cfg);
  REQUIRE(fast.rows() == 8);  // ceil(1600 / 200)
  CHECK(dg_test::max_abs_diff(fast, naive) < 1e-12);
}

TEST_CASE("speech feature: Slaney mel filterbank has librosa's shape and band areas", "[audio]") {
  FeatureMatrix w = slaney_mel_filterbank(16000, 800, 80, 20, 7600);
  REQUIRE(w.rows() == 80);
  REQUIRE(w.cols() == 401);
  CHECK(w.minCoeff() >= 0);
  for (int i = 0; i < 80; ++i) REQUIRE(w.row(i).maxCoeff() > 0);
  CHECK(w.col(0).sum() == 0);  // 0 Hz is below fmin
  CHECK(w.col(400).sum() == 0);  // 8 kHz is above fmax
}

TEST_CASE("speech feature: log-mel at 80 fps after -20 LUFS matches ZeroEGGS (1e-6)", "[audio]") {
  if (dg_test::fixtures_missing(kSynth)) return;
  std::vector<float> x = synth_input();
  // As NumPy applies pyloudnorm's gain to a float32 array: in float32.
  const float gain = static_cast<float>(std::pow(10.0, (-20.0 - (-13.154913575923116)) / 20.0));
  for (float& s : x) s *= gain;
  FeatureMatrix ours = zeggs_logmel(x);
  FeatureMatrix ref = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/audio_synth_logmel80fps_loudnorm.csv"));
  CHECK(dg_test::max_abs_diff(ours, ref) < 1e-9);  // the fixture asks 1e-6; we agree to ~1e-13
}

TEST_CASE("speech feature: 81-d feature at 60 fps matches ZeroEGGS with and without loudness normalisation", "[audio]") {
  if (dg_test::fixtures_missing(kSynth)) return;
  const std::vector<float> x = synth_input();
  const int64_t n = frames_covered(x.size(), 16000, 60);
  REQUIRE(n == 150);
  FeatureMatrix with = zeggs_speech_feature(x, 60, n);
  FeatureMatrix ref = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/audio_synth_feat60_loudnorm.csv"));
  // ~5e-7 remains: the reference stores the interpolated feature as float32 (energy is up to ~8).
  CHECK(dg_test::max_abs_diff(with, ref) < 1e-5);
  SpeechFeatureConfig raw;
  raw.loudness_normalise = false;
  FeatureMatrix without = zeggs_speech_feature(x, 60, n, raw);
  FeatureMatrix ref_raw = read_numeric_csv(dg_test::fixture("golden/zeggs_pipeline/audio_synth_feat60_noloudnorm.csv"));
  CHECK(dg_test::max_abs_diff(without, ref_raw) < 1e-5);
  // And the two differ, so the comparison sees the normalisation.
  CHECK(dg_test::max_abs_diff(with, without) > 1e-3);
}

TEST_CASE("speech feature: 20 fps sampling and end clamping", "[audio]") {
  std::vector<float> x = dg_test::sine(200, 1.0, 16000, 0.3);
  FeatureMatrix f = zeggs_speech_feature(x, 20, 25);  // 5 frames past the end: clamped to the last
  REQUIRE(f.rows() == 25);
  REQUIRE(f.cols() == kSpeechFeatureDim);
  CHECK(f.row(24) == f.row(21));
  CHECK(frames_covered(16000, 16000, 20) == 20);
  CHECK(frames_covered(15999, 16000, 20) == 19);
}
