// Does training learn? A small model is trained on the synthetic set by dg-train (the quick-start
// configuration at a test size) and sampled by the code of `dg-eval learning`, with dg-sample's
// default settings. A regression in any layer that stops the model learning its speech
// conditioning fails here; the loss alone would not show it.
//
// What a model this size learns in a minute or two (measured on this set; see docs/eval.md): the
// posture of the emotion asked for (since the synthetic voice no longer names the emotion and the
// sampler starts from the emotion's mean seed), and the hands rising into the gesture space with
// the speech (speech_r_height with the data's sign). The beats (wrist speed against loudness) are
// not learned at this budget on this set: measured 0.04 against a control of 0.11, so they are
// not asserted here; the quick start's larger budget is where they show (README).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "../apps/run_program.hpp"
#include "learning_eval.hpp"
#include "learning_fixture.hpp"
#include "sampling_model.hpp"

namespace fs = std::filesystem;

TEST_CASE("a small model trained on the synthetic set follows the speech and the emotion", "[eval][learning]") {
  const std::string dir = dgtest::scratch_dir("learning_train_" + std::to_string(getpid()));
  const std::string dataset = dgtest::write_learning_dataset(dir, 16, 4);  // 4 train takes of 16 s per emotion
  // The quick start's model at latent width 128, windows of 44 frames, batch 16.
  const dgtest::ProgramResult train = dgtest::run_program(
      "dg-train", "--config " + std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" + dataset +
                      " --set train.output_dir=" + dir + "/run --set train.steps=1500 --set train.val_every=0"
                      " --set train.checkpoint_every=1500 --set train.batch_size=16 --set model.n_poses=44"
                      " --set model.latent_dim=128 --set model.style_latent=32 --set model.audio_latent=64"
                      " --set model.ff_size=512 --set model.local_heads=4 --set train.p_seed_mask=0.5");
  INFO(train.output);
  REQUIRE(train.exit_code == 0);
  const std::string checkpoint = dir + "/run/ckpt-00001500.h5";
  REQUIRE(fs::exists(checkpoint));

  const dg::SamplingModel model = dg::load_sampling_model(checkpoint);
  dg::LearningRunOptions o;  // dg-sample's defaults: DDIM 50 steps, smoothing on
  o.settings.progress = false;
  const dg::LearningReport r = dg::run_learning_eval(model, dataset, o);
  INFO(dg::format_learning_report(r));
  // The data itself: speed and height both follow the loudness.
  REQUIRE(r.get("speech_r_truth") > 0.5);
  const double truth_h = r.get("speech_r_height_truth");
  REQUIRE(std::abs(truth_h) > 0.3);
  // The samples: height with the data's sign, clear of the control (another clip's speech).
  // Measured (deterministic for this code and seed): height 0.17 against the data's 0.44, control
  // 0.10. An untrained model gives it near its control.
  const double h = r.get("speech_r_height") * (truth_h > 0 ? 1 : -1);
  const double h_control = r.get("speech_r_height_control") * (truth_h > 0 ? 1 : -1);
  CHECK(h >= 0.3 * std::abs(truth_h));
  CHECK(h - h_control >= 0.04);
  // Emotion: the posture classifier names the emotion asked for well above chance (1/6).
  // Measured: posture 0.69, all groups 0.50; the classifier gives 0.83 on the recordings.
  CHECK(r.get("emotion_accuracy_truth") >= 0.75);
  CHECK(r.get("emotion_accuracy_posture") >= 0.45);
  CHECK(r.get("emotion_accuracy") >= 0.3);
  fs::remove_all(dir);
}
