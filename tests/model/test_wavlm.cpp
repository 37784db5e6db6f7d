// WavLM against the PyTorch reference (tests/reference/wavlm_ref.py, written from docs/wavlm.md):
// small configurations through every file form, and the real Large shapes (label "large").
#include <catch2/catch.hpp>

#include <cmath>
#include <unistd.h>

#include "common/python_reference.hpp"
#include "common/skip_bf16.hpp"
#include "nn/wavlm.hpp"
#include "nn/wavlm_windows.hpp"
#include "tensor/npy.hpp"
#include "tensor/rng.hpp"

using namespace dg;

namespace {

// A speech-like test signal: a few harmonics with a wandering pitch plus noise, in [-1, 1].
std::vector<real> test_wave(int64_t n, uint64_t seed) {
  Generator g(seed);
  std::vector<real> noise(static_cast<size_t>(n));
  g.normal(noise.data(), n);
  std::vector<real> w(static_cast<size_t>(n));
  double phase = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double f0 = 140 + 40 * std::sin(2 * M_PI * 0.7 * i / 16000.0);
    phase += 2 * M_PI * f0 / 16000.0;
    w[i] = static_cast<real>(0.3 * std::sin(phase) + 0.15 * std::sin(2 * phase + 0.3) + 0.05 * noise[i]);
  }
  return w;
}

// max |ours − ref| / max |ref| against a reference .npy.
double relative_difference(const Tensor& ours, const std::string& ref_path) {
  const NpyArray ref = read_npy(ref_path);
  REQUIRE(ours.shape() == ref.shape);
  double diff = 0, scale = 0;
  for (int64_t i = 0; i < ours.numel(); ++i) {
    diff = std::max(diff, std::abs(double(ours[i]) - ref.values[i]));
    scale = std::max(scale, std::abs(ref.values[i]));
  }
  return diff / scale;
}

// Relative difference of the final features: max |ours − torch| / max |torch|.
double compare(const WavLM& m, const std::string& model, const std::vector<real>& wav, const std::string& dir,
               const std::string& tag) {
  write_npy(dir + "/" + tag + ".wav.npy", Shape{int64_t(wav.size())}, std::vector<double>(wav.begin(), wav.end()));
  REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "run --model " + model + " --wav " + dir + "/" + tag +
                                                            ".wav.npy --out " + dir + "/" + tag + ".ref.npy") == 0);
  const Tensor ours = m.extract_features(wav.data(), int64_t(wav.size()));
  return relative_difference(ours, dir + "/" + tag + ".ref.npy");
}

void make_model(const std::string& path, const std::string& config, const std::string& variant) {
  REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "make --config " + config + " --variant " + variant + " --out " + path) == 0);
}

}  // namespace

TEST_CASE("wavlm: relative position buckets as upstream defines them") {
  // docs/wavlm.md: bucket(0) = 0, bucket(-1) = 1, bucket(1) = 161, bucket(79) = 239,
  // bucket(80) = 240, bucket(-80) = 80, bucket(±218) = 274 / 114, and the far-bucket starts.
  CHECK(wavlm_relative_bucket(0, 320, 800) == 0);
  CHECK(wavlm_relative_bucket(-1, 320, 800) == 1);
  CHECK(wavlm_relative_bucket(1, 320, 800) == 161);
  CHECK(wavlm_relative_bucket(79, 320, 800) == 239);
  CHECK(wavlm_relative_bucket(80, 320, 800) == 240);
  CHECK(wavlm_relative_bucket(-80, 320, 800) == 80);
  CHECK(wavlm_relative_bucket(218, 320, 800) == 274);
  CHECK(wavlm_relative_bucket(-218, 320, 800) == 114);
  CHECK(wavlm_relative_bucket(-692, 320, 800) == 154);
  CHECK(wavlm_relative_bucket(-693, 320, 800) == 155);
  CHECK(wavlm_relative_bucket(-713, 320, 800) == 155);  // the closest call: 75.99996
  CHECK(wavlm_relative_bucket(-714, 320, 800) == 156);
  CHECK(wavlm_relative_bucket(-777, 320, 800) == 158);
  CHECK(wavlm_relative_bucket(-778, 320, 800) == 159);
  CHECK(wavlm_relative_bucket(-20000, 320, 800) == 159);
  CHECK(wavlm_relative_bucket(20000, 320, 800) == 319);
}

TEST_CASE("wavlm: conv_feature_layers strings and cfg defaults") {
  const auto l = parse_conv_feature_layers("[(512,10,5)] + [(512,3,2)] * 4 + [(512,2,2)] * 2");
  REQUIRE(l.size() == 7);
  CHECK(l[0].kernel == 10);
  CHECK(l[4].stride == 2);
  CHECK(l[6].kernel == 2);
  CHECK(parse_conv_feature_layers("[(4,3,2),(8,2,2)]*2").size() == 4);
  CHECK_THROWS_WITH(parse_conv_feature_layers("[(512,10)]"), Catch::Contains("conv_feature_layers"));
  CHECK_THROWS_WITH(parse_conv_feature_layers("__import__('os')"), Catch::Contains("expected '['"));
  WavLMConfig c;
  CHECK(c.frames_for(70400) == 219);
  CHECK(c.frames_for(16000) == 49);
  CHECK(c.frames_for(80000) == 249);
  CHECK(c.frames_for(399) == 0);
  CHECK(c.max_distance == 1280);  // upstream's default, not Large's 800
}

// The small tests' files, written once by one Python process (wavlm_ref.py suite).
const std::string& small_dir() {
  static const std::string dir = [] {
    const std::string d = dgtest::fresh_scratch_dir("wavlm_small_" + std::to_string(::getpid()));
    auto save = [&](const std::string& name, const std::vector<real>& w) {
      write_npy(d + "/" + name, Shape{int64_t(w.size())}, std::vector<double>(w.begin(), w.end()));
    };
    save("wav.npy", test_wave(8000, 1));  // 199 frames: past max_distance 40, the capped buckets
    save("wav_base.npy", test_wave(6000, 2));
    save("wav_long.npy", test_wave(150000, 5));  // 9.4 s: two DSG windows and a remainder
    REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "suite --dir " + d) == 0);
    return d;
  }();
  return dir;
}


TEST_CASE("wavlm: small models match PyTorch through every file form") {
  SKIP_WITHOUT_TORCH();
  const std::string dir = small_dir();
  const std::vector<real> wav = test_wave(8000, 1);
  for (const char* variant : {"path", "fileobj", "legacy", "views"}) {
    INFO(variant);
    const auto m = WavLM::load(dir + "/small_" + std::string(variant) + ".pt");
    const double rel = relative_difference(m->extract_features(wav.data(), int64_t(wav.size())), dir + "/small.ref.npy");
    INFO("max |ours − torch| / max |torch| = " << rel);
    CHECK(rel <= 1e-4);
  }
  // Base's structure: GroupNorm front end, post-LN, conv bias, odd position kernel, no projection.
  const auto base = WavLM::load(dir + "/base.pt");
  CHECK(base->config().max_distance == 1280);  // absent from its cfg: upstream's default
  const std::vector<real> wb = test_wave(6000, 2);
  const double rel = relative_difference(base->extract_features(wb.data(), int64_t(wb.size())), dir + "/base.ref.npy");
  INFO("base: max |ours − torch| / max |torch| = " << rel);
  CHECK(rel <= 1e-4);
}

TEST_CASE("wavlm: bf16 products stay within bf16 rounding of float32's features", "[bf16]") {
  SKIP_WITHOUT_TORCH();
  SKIP_WITHOUT_BF16();
  const std::string dir = small_dir();
  const std::vector<real> wav = test_wave(8000, 1);
  const auto f32 = WavLM::load(dir + "/small_path.pt");
  const auto b16 = WavLM::load(dir + "/small_path.pt", Precision::BF16);
  CHECK(f32->precision() == Precision::Float32);
  CHECK(b16->precision() == Precision::BF16);
  CHECK(b16->weight_bytes() < f32->weight_bytes());  // the packs in half the bytes (biases and norms stay)
  const Tensor a = f32->extract_features(wav.data(), int64_t(wav.size()));
  const Tensor b = b16->extract_features(wav.data(), int64_t(wav.size()));
  REQUIRE(a.shape() == b.shape());
  double d2 = 0, n2 = 0;
  for (int64_t i = 0; i < a.numel(); ++i) d2 += (double(b[i]) - a[i]) * (double(b[i]) - a[i]), n2 += double(a[i]) * a[i];
  const double rms = std::sqrt(d2 / n2);
  INFO("bf16 vs float32 features, relative RMS " << rms << "; against PyTorch " << relative_difference(b, dir + "/small.ref.npy"));
  // Measured 6.1e-3 here, and 6.2e-3 on the Large shapes (dg-bench wavlm); bf16 rounds by up to 2⁻⁹ ≈ 2e-3.
  CHECK(rms < 2e-2);
  CHECK(rms > 1e-4);  // the products did run in bf16
}

TEST_CASE("wavlm: DSG's 4.4 s windows resampled to 88 frames as in DSG's sample.py") {
  SKIP_WITHOUT_TORCH();
  const auto m = WavLM::load(small_dir() + "/small_path.pt");
  const std::vector<real> wav = test_wave(150000, 5);
  const Tensor w = dsg_wavlm_windows(*m, wav);
  CHECK(w.shape() == Shape{2, 88, 48});
  const double rel = relative_difference(w, small_dir() + "/windows.ref.npy");
  INFO("max |ours − torch| / max |torch| = " << rel);
  CHECK(rel <= 1e-4);
  CHECK_THROWS_WITH(dsg_wavlm_windows(*m, std::vector<real>(60000, 0.1f)), Catch::Contains("shorter than one"));
}

TEST_CASE("wavlm: a file whose names or shapes do not fit is refused listing all of them") {
  SKIP_WITHOUT_TORCH();
  try {
    WavLM::load(small_dir() + "/bad.pt");
    FAIL("a mismatched WavLM file was accepted");
  } catch (const Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("missing (1)") != std::string::npos);
    CHECK(msg.find("encoder.layers.1.fc2.bias") != std::string::npos);
    CHECK(msg.find("unexpected (1)") != std::string::npos);
    CHECK(msg.find("extra.weight") != std::string::npos);
    CHECK(msg.find("encoder.layers.0.fc1.weight (file (3, 3)") != std::string::npos);
  }
}

// The real Large shapes (hidden tag: ctest runs it as its own test, label "large"; exclude
// with `ctest -LE large`): 1.26 GB of random weights, one DSG window (4.4 s, 219 frames) and one
// clip longer than 16 s (820 frames: relative distances past 778, the capped buckets).
TEST_CASE("wavlm: Large shapes on a 4.4 s window and a 16.4 s clip", "[.large]") {
  SKIP_WITHOUT_TORCH();
  const std::string dir = dgtest::fresh_scratch_dir("wavlm_large");
  const std::string model = dir + "/WavLM-Large.pt";
  make_model(model, "large", "fileobj");
  const std::unique_ptr<WavLM> m = WavLM::load(model);
  CHECK(m->sha256().size() == 64);
  const double window = compare(*m, model, test_wave(70400, 3), dir, "window");
  INFO("4.4 s window: max |ours − torch| / max |torch| = " << window);
  CHECK(window <= 1e-4);
  const double clip = compare(*m, model, test_wave(262400, 4), dir, "clip");
  INFO("16.4 s clip: max |ours − torch| / max |torch| = " << clip);
  CHECK(clip <= 1e-4);
  std::filesystem::remove(model);
}
