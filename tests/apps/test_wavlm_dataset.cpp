// WavLM from a folder of takes to a BVH: dg-prepare DIR --wavlm (DSG's per-window features and
// whole-file features), a few dg-train steps, dg-sample --wavlm on a sound file; the WavLM file's
// SHA-256 travels from the dataset to the checkpoint, and another or a missing WavLM file is
// refused naming both. The WavLM files are small random-weight models written by PyTorch
// (tests/reference/wavlm_ref.py make); the cases skip without torch.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "common/python_reference.hpp"
#include "data/bvh.hpp"
#include "data/dataset_file.hpp"
#include "data/precomputed_features.hpp"
#include "data/speech_input.hpp"
#include "nn/wavlm.hpp"
#include "nn/wavlm_windows.hpp"
#include "run_program.hpp"
#include "tensor/bf16.hpp"
#include "tensor/h5.hpp"
#include "tensor/sha256.hpp"
#include "tensor/threads.hpp"
#include "train/window_dataset.hpp"

using namespace dg;
namespace fs = std::filesystem;

namespace {

// Takes (6 styles x one 5 s take), two tiny WavLM files at 50 fps (seeds 0 and 1) and the datasets of both
// modes, made once per process.
struct Fixture {
  std::string dir, takes, wavlm, other_wavlm, windows_set, whole_set;
  std::string prepare_output;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.dir = dgtest::fresh_scratch_dir("wavlm_dataset_" + std::to_string(::getpid()));
    x.takes = x.dir + "/takes";
    x.wavlm = x.dir + "/wavlm_small.pt";
    x.other_wavlm = x.dir + "/wavlm_other.pt";
    x.windows_set = x.dir + "/windows.h5";
    x.whole_set = x.dir + "/whole.h5";
    REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "make --config tiny-50fps --seed 0 --out " + x.wavlm) == 0);
    REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "make --config tiny-50fps --seed 1 --out " + x.other_wavlm) == 0);
    auto r = dgtest::run_program("dg-prepare", "--synthetic " + x.takes + " --train-takes 1 --valid-takes 0 --seconds 5");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    r = dgtest::run_program("dg-prepare", x.takes + " --valid-fraction 0 --wavlm " + x.wavlm + " -o " + x.windows_set);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    x.prepare_output = r.output;
    r = dgtest::run_program("dg-prepare", x.takes + " --valid-fraction 0 --wavlm " + x.wavlm + " --wavlm-mode whole -o " +
                                              x.whole_set);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return x;
  }();
  return f;
}

// The stored (rows, cols) float32 values of `path` in `file`, as doubles.
std::vector<double> stored(const std::string& file, const std::string& path, Shape* shape) {
  H5File f(file, H5File::Mode::Read);
  return f.read_f64(path, shape);
}

double max_abs_difference(const std::vector<double>& a, const Tensor& b) {
  REQUIRE(static_cast<int64_t>(a.size()) == b.numel());
  double d = 0;
  for (int64_t i = 0; i < b.numel(); ++i) d = std::max(d, std::abs(a[static_cast<size_t>(i)] - double(b[i])));
  return d;
}

// The clip's speech as the dataset build reads it (16 kHz, static -23 LUFS gain).
std::vector<real> clip_speech(const std::string& wav) {
  const Audio a = prepare_speech(wav);
  return std::vector<real>(a.samples.begin(), a.samples.end());
}

}  // namespace

TEST_CASE("dg-prepare DIR --wavlm: DSG's per-window features and the WavLM file's SHA-256 in the dataset", "[wavlm-dataset]") {
  SKIP_WITHOUT_TORCH();
  const Fixture& x = fixture();
  const std::string sha = file_sha256(x.wavlm);
  CHECK_THAT(x.prepare_output, Catch::Contains(sha));  // printed when the model loads
  H5File f(x.windows_set, H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  CHECK(info.header.audio_dim == 32);
  CHECK(info.header.audio_feature == "precomputed");
  CHECK(info.header.audio_windows);
  CHECK(info.header.wavlm.mode == "dsg-windows");
  CHECK(info.header.wavlm.sha256 == sha);
  CHECK(info.header.wavlm.file == x.wavlm);
  CHECK_THAT(info.header.config_yaml, Catch::Contains("kind: wavlm") && Catch::Contains(sha));
  REQUIRE(info.clip_names.size() == 6);
  const std::string clip = info.clip_names[0];
  const int64_t frames = f.attr_int("/clips/" + clip, "frames");
  REQUIRE(frames == 100);  // 5 s at 20 fps: one 88-frame window at stride 10

  // The stored values are WavLM's on exactly DSG's slices of the clip's speech.
  const auto model = WavLM::load(x.wavlm);
  const std::vector<real> speech = clip_speech(x.takes + "/train/" + clip + ".wav");
  Shape shape;
  const std::vector<double> windows = stored(x.windows_set, "/clips/" + clip + "/audio_windows", &shape);
  CHECK(shape == Shape({1, 88, 32}));
  CHECK(max_abs_difference(windows, dsg_wavlm_training_windows(*model, speech, frames, {0})) <= 1e-6);
  const std::vector<double> per_frame = stored(x.windows_set, "/clips/" + clip + "/audio", &shape);
  CHECK(shape == Shape({100, 32}));
  CHECK(max_abs_difference(per_frame, dsg_wavlm_frames(*model, speech, frames)) <= 1e-6);
  // A window's own features differ from the frame-aligned ones (another stretch of speech).
  CHECK(std::abs(windows[0] - per_frame[0]) > 1e-4);

  // The training windows carry the per-window features, streamed or in memory alike.
  const std::vector<std::string> styles = {"Happy", "Sad", "Neutral", "Old", "Angry", "Relaxed"};
  const WindowDataset memory(x.windows_set, "train", styles, 88, false, DataLoading::Memory);
  const WindowDataset stream(x.windows_set, "train", styles, 88, false, DataLoading::Stream);
  REQUIRE(memory.size() == 6);
  const TrainBatch a = memory.batch({0, 3}), b = stream.batch({0, 3});
  CHECK(a.audio.to_vector() == b.audio.to_vector());
  CHECK(a.motion.to_vector() == b.motion.to_vector());
  CHECK(max_abs_difference(windows, a.audio.rows(0, 1).reshape(Shape{88, 32})) == 0);
  CHECK_THROWS_WITH(WindowDataset(x.windows_set, "train", styles, 80, false),
                    Catch::Contains("per 88-frame window") && Catch::Contains("n_poses"));
}

TEST_CASE("dg-prepare DIR --wavlm --wavlm-mode whole: the whole clip's features at the dataset rate", "[wavlm-dataset]") {
  SKIP_WITHOUT_TORCH();
  const Fixture& x = fixture();
  H5File f(x.whole_set, H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  CHECK_FALSE(info.header.audio_windows);
  CHECK(info.header.wavlm.mode == "whole");
  CHECK(info.header.wavlm.sha256 == file_sha256(x.wavlm));
  const std::string clip = info.clip_names[1];
  CHECK_FALSE(f.exists("/clips/" + clip + "/audio_windows"));
  const auto model = WavLM::load(x.wavlm);
  const std::vector<real> speech = clip_speech(x.takes + "/train/" + clip + ".wav");
  const Tensor whole = model->extract_features(speech.data(), static_cast<int64_t>(speech.size()));  // (249, 32) at 50 fps
  FeatureMatrix src(whole.dim(0), whole.dim(1));
  for (int64_t i = 0; i < whole.numel(); ++i) src.data()[i] = whole[i];
  const FeatureMatrix expected = precomputed_to_motion_rate(src, 50, 20, 100, "expected");
  Shape shape;
  const std::vector<double> audio = stored(x.whole_set, "/clips/" + clip + "/audio", &shape);
  REQUIRE(shape == Shape({100, 32}));
  double d = 0;
  for (int64_t i = 0; i < expected.size(); ++i) d = std::max(d, std::abs(audio[static_cast<size_t>(i)] - expected.data()[i]));
  CHECK(d <= 1e-6);
}

TEST_CASE("dg-train on a WavLM dataset records the features and dg-sample --wavlm turns a .wav into a BVH", "[wavlm-dataset]") {
  SKIP_WITHOUT_TORCH();
  const Fixture& x = fixture();
  const std::string sha = file_sha256(x.wavlm), other_sha = file_sha256(x.other_wavlm);
  const std::string speech = x.takes + "/train/001_Happy_0.wav";
  for (const std::string mode : {"dsg-windows", "whole"}) {
    INFO(mode);
    const std::string run = x.dir + "/run_" + mode;
    const std::string dataset = mode == "whole" ? x.whole_set : x.windows_set;
    const auto train = dgtest::run_program(
        "dg-train", std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" + dataset +
                        " --set data.audio_feature=precomputed --set data.audio_dim=32 --set sample.guidance=1 --set train.output_dir=" + run +
                        " --set train.steps=2 --set train.batch_size=3 --set train.val_every=0 --set train.log_every=1"
                        " --set train.checkpoint_every=2 --threads 2");
    INFO(train.output);
    REQUIRE(train.exit_code == 0);
    const std::string ck = run + "/ckpt-00000002.h5";
    {
      H5File c(ck, H5File::Mode::Read);
      CHECK(c.attr_string("/", "wavlm_mode") == mode);
      CHECK(c.attr_string("/", "wavlm_sha256") == sha);
      CHECK(c.attr_string("/", "wavlm_file") == x.wavlm);
    }
    const std::string common = "--checkpoint " + ck + " --audio " + speech + " --emotion Happy --steps 2 --seed 1 --no-progress";
    const std::string bvh = run + "/happy.bvh";
    const auto ok = dgtest::run_program("dg-sample", common + " --wavlm " + x.wavlm + " --out " + bvh);
    INFO(ok.output);
    REQUIRE(ok.exit_code == 0);
    const Bvh out = read_bvh(bvh);
    CHECK(out.frames == 300);  // 5 s at 60 fps
    CHECK(out.skeleton().joints() > 1);
    CHECK(std::all_of(out.motion.begin(), out.motion.end(), [](double v) { return std::isfinite(v); }));
    if (bf16_supported()) {
      // --precision bf16: WavLM's products in bf16 too (its load line says so); the motion stays
      // close to float32's.
      const std::string bvh16 = run + "/happy_bf16.bvh";
      const auto b16 = dgtest::run_program("dg-sample", common + " --wavlm " + x.wavlm + " --precision bf16 --out " + bvh16);
      INFO(b16.output);
      REQUIRE(b16.exit_code == 0);
      CHECK_THAT(b16.output, Catch::Contains("MB, bf16)") && !Catch::Contains("MB, float32)"));
      const Bvh o16 = read_bvh(bvh16);
      REQUIRE(o16.motion.size() == out.motion.size());
      double worst = 0;
      for (size_t i = 0; i < out.motion.size(); ++i) worst = std::max(worst, std::abs(o16.motion[i] - out.motion[i]));
      INFO("largest channel difference, bf16 vs float32: " << worst);
      CHECK(worst > 0);
      CHECK(worst < 1.0);  // degrees (cm for the root); measured 0.10 (dsg-windows) and 0.08 (whole)
    }

    // Another WavLM file: both SHA-256s named, nothing written.
    const std::string bad = run + "/other.bvh";
    auto r = dgtest::run_program("dg-sample", common + " --wavlm " + x.other_wavlm + " --out " + bad);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains(sha) && Catch::Contains(other_sha) && Catch::Contains(x.other_wavlm));
    CHECK_FALSE(fs::exists(bad));
    // No WavLM file, or one that is not there: the expected file and SHA-256 named.
    r = dgtest::run_program("dg-sample", common + " --out " + bad);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains("--wavlm") && Catch::Contains(sha));
    r = dgtest::run_program("dg-sample", common + " --wavlm " + x.dir + "/nowhere.pt --out " + bad);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains("nowhere.pt") && Catch::Contains(sha));
    CHECK_FALSE(fs::exists(bad));
  }
}

TEST_CASE("dg-prepare --wavlm: bad options and files exit non-zero naming them and leave no dataset", "[wavlm-dataset]") {
  const std::string dir = dgtest::fresh_scratch_dir("wavlm_dataset_options_" + std::to_string(::getpid()));
  const std::string out = dir + "/out.h5";
  const std::string takes = dir + "/takes";
  auto r = dgtest::run_program("dg-prepare", "--synthetic " + takes + " --train-takes 1 --valid-takes 0 --seconds 5");
  REQUIRE(r.exit_code == 0);
  const std::string wav = takes + "/train/001_Happy_0.wav";
  struct Case {
    std::string args, named;
  };
  std::vector<Case> cases = {
      {"--wavlm-mode whole", "--wavlm-mode needs --wavlm"},
      {"--wavlm " + dir + "/missing.pt", dir + "/missing.pt"},
      {"--wavlm " + wav, wav},  // not a PyTorch file
      {"--wavlm " + wav + " --wavlm-mode sliding", "--wavlm-mode: 'sliding'"},
      {"--wavlm " + wav + " --audio-features " + dir, "--wavlm and --audio-features"},
  };
  if (dgtest::python_torch_available()) {
    const std::string model = dir + "/small.pt";
    REQUIRE(dgtest::run_python_reference("wavlm_ref.py", "make --config tiny-50fps --seed 0 --out " + model) == 0);
    cases.push_back({"--wavlm " + model + " --fps 30", "--fps 20 and --window 88"});
  }
  for (const Case& c : cases) {
    INFO(c.args);
    r = dgtest::run_program("dg-prepare", takes + " " + c.args + " -o " + out);
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains(c.named));
    CHECK_FALSE(fs::exists(out));
  }
}
