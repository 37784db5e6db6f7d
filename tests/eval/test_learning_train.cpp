// Does training learn? A small model is trained on the synthetic set by dg-train (the quick-start
// configuration at a test size) and sampled by the code of `dg-eval learning`, with dg-sample's
// default settings. A regression in any layer that stops the model learning its speech
// conditioning fails here; the loss alone would not show it.
//
// What a model this size learns in a minute or two (measured on this set; see docs/eval.md): the
// beats (wrist speed against loudness, clear of the control), and the posture of the emotion
// asked for (since the synthetic voice no longer names the emotion and the sampler starts from
// the emotion's mean seed). Before the quick start's velocity loss and sampler settings this
// model learned the hands' height with the speech instead (speech_r_height with the data's sign)
// and not the beats (speech r 0.04, control 0.11); now it is the other way round (height 0.12
// and -0.03 against the data's -0.44), so the height is not asserted here. The quick start's
// larger model learns both (README).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "../apps/run_program.hpp"
#include "common/skip_bf16.hpp"
#include "learning_eval.hpp"
#include "learning_fixture.hpp"
#include "sampling_model.hpp"

namespace fs = std::filesystem;

namespace {

// The quick start's model at latent width 128, windows of 44 frames, batch 16, trained by
// dg-train for `steps` in `precision`; returns the run folder.
std::string train_small(const std::string& dir, const std::string& dataset, const std::string& name, int steps,
                        const std::string& precision) {
  const std::string out = dir + "/" + name, n = std::to_string(steps);
  const dgtest::ProgramResult train = dgtest::run_program(
      "dg-train", "--config " + std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" + dataset +
                      " --set train.output_dir=" + out + " --set train.steps=" + n + " --set train.val_every=0"
                      " --set train.checkpoint_every=" + n + " --set train.batch_size=16 --set model.n_poses=44"
                      " --set model.latent_dim=128 --set model.style_latent=32 --set model.audio_latent=64"
                      " --set model.ff_size=512 --set model.local_heads=4 --set train.p_seed_mask=0.5"
                      " --set train.log_every=50 --set train.precision=" + precision);
  INFO(train.output);
  REQUIRE(train.exit_code == 0);
  return out;
}

// The logged losses (train_log.jsonl: the mean of each log_every window).
std::vector<double> logged_losses(const std::string& run) {
  std::ifstream in(run + "/train_log.jsonl");
  std::vector<double> losses;
  for (std::string line; std::getline(in, line);) {
    const size_t at = line.find("\"loss\": ");
    if (at != std::string::npos) losses.push_back(std::stod(line.substr(at + 8)));
  }
  return losses;
}

// The learning figures every trained model of this test must reach (dg-sample's defaults, i.e.
// the checkpoint's recommended sampler settings). Measured (deterministic for this code and
// seed), with the quick start's weight average, guidance 2 and 100 DDIM steps: float32 speech r
// 0.42 against a control of 0.00, posture 0.61, all groups 0.64, FD 69; bf16 speech r 0.52
// (control 0.01), posture 0.56, all groups 0.44, FD 66 (with the feed-forward block's hidden
// activation kept in bf16; before, r 0.50, posture 0.50, all groups 0.44); the classifier gives
// 0.83 on the recordings.
// (With 50 DDIM steps: float32 r 0.40, posture 0.61, all 0.50; bf16 0.46, 0.53, 0.53. Before the
// weight average: float32 r 0.30, posture 0.47, all 0.31; bf16 0.40, 0.64, 0.67.) An untrained model
// gives speech r near its control and the emotions at chance (1/6; 36 samples, so one standard
// error is 0.06): each emotion threshold is at least three standard errors above chance and 1.5
// below both precisions' values (bf16's all groups, 0.44, is the closest), the speech ones more.
void check_learned(const std::string& checkpoint, const std::string& dataset) {
  REQUIRE(fs::exists(checkpoint));
  const dg::SamplingModel model = dg::load_sampling_model(checkpoint);
  dg::LearningRunOptions o;  // dg-sample's defaults: the checkpoint's recommended sampler
  o.settings.progress = false;
  const dg::LearningReport r = dg::run_learning_eval(model, dataset, o);
  std::cout << checkpoint << ":\n" << dg::format_learning_report(r) << std::flush;  // kept in the ctest log
  INFO(dg::format_learning_report(r));
  // The data itself: the wrist speed follows the loudness.
  REQUIRE(r.get("speech_r_truth") > 0.5);
  // The samples: the beats follow their own speech, clear of the control (another clip's speech).
  CHECK(r.get("speech_r") >= 0.25);
  CHECK(r.get("speech_r") - r.get("speech_r_control") >= 0.2);
  // Emotion: the posture classifier names the emotion asked for well above chance.
  CHECK(r.get("emotion_accuracy_truth") >= 0.75);
  CHECK(r.get("emotion_accuracy_posture") >= 0.4);
  CHECK(r.get("emotion_accuracy") >= 0.35);
}

}  // namespace

TEST_CASE("a small model trained on the synthetic set follows the speech and the emotion", "[eval][learning]") {
  const std::string dir = dgtest::scratch_dir("learning_train_" + std::to_string(getpid()));
  const std::string dataset = dgtest::write_learning_dataset(dir, 16, 4);  // 4 train takes of 16 s per emotion
  const std::string run = train_small(dir, dataset, "run", 1500, "float32");
  check_learned(run + "/ckpt-00001500.h5", dataset);
  fs::remove_all(dir);
}

TEST_CASE("bf16 training (train.precision: bf16) follows float32's loss curve and learns as well",
          "[eval][learning][bf16]") {
  SKIP_WITHOUT_BF16();
  const std::string dir = dgtest::scratch_dir("learning_train_bf16_" + std::to_string(getpid()));
  const std::string dataset = dgtest::write_learning_dataset(dir, 16, 4);
  // The same run in both precisions (same seed: the same batches, draws and initial weights),
  // first 300 steps: each 50-step mean loss of bf16 within 5 % of float32's. Measured: 1.6 % at
  // worst; after 1500 bf16 steps the figures in check_learned's comment.
  const std::vector<double> f32 = logged_losses(train_small(dir, dataset, "f32", 300, "float32"));
  const std::string run = train_small(dir, dataset, "bf16", 1500, "bf16");
  const std::vector<double> b16 = logged_losses(run);
  REQUIRE(f32.size() == 6);
  REQUIRE(b16.size() == 30);
  double worst = 0;
  for (size_t i = 0; i < f32.size(); ++i) worst = std::max(worst, std::abs(b16[i] - f32[i]) / f32[i]);
  std::cout << "bf16 vs float32, 50-step mean losses over 300 steps: worst relative gap " << worst << "\n";
  INFO("worst relative gap of the 50-step mean losses over 300 steps: " << worst);
  CHECK(worst < 0.05);
  CHECK(worst > 0);  // bf16 products did run: the curves are not the same bit for bit
  // And the bf16 model learns what the float32 one does.
  check_learned(run + "/ckpt-00001500.h5", dataset);
  fs::remove_all(dir);
}
