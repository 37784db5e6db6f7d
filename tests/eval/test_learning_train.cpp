// Does training learn? A small model is trained on the synthetic set by dg-train (the quick-start
// configuration at a test size) and sampled by the code of `dg-eval learning`, with dg-sample's
// default settings. A regression in any layer that stops the model learning its speech
// conditioning fails here; the loss alone would not show it.
//
// What a model this size learns in a minute or two (measured on this set; see docs/eval.md): the hands
// rise into the gesture space with the speech (speech_r_height close to the data's) and the wrist
// speed follows the loudness above its control. The emotion is not learned yet at this budget
// (issue: the style conditioning is learned only from the seed-dropped, high-noise samples), so
// the emotion figures are checked for range, not for level.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "../apps/run_program.hpp"
#include "learning_eval.hpp"
#include "learning_fixture.hpp"
#include "sampling_model.hpp"

namespace fs = std::filesystem;

TEST_CASE("a small model trained on the synthetic set follows the speech", "[eval][learning]") {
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
  // The samples: height with the data's sign, clear of the control (another clip's speech);
  // speed above its control. Measured over runs of this test: height 0.20-0.45 against the data's
  // 0.54, control below 0.14; speed 0.10-0.15 against a control near 0. An untrained model gives
  // both near their controls.
  const double h = r.get("speech_r_height") * (truth_h > 0 ? 1 : -1);
  const double h_control = r.get("speech_r_height_control") * (truth_h > 0 ? 1 : -1);
  CHECK(h >= 0.3 * std::abs(truth_h));
  CHECK(h - h_control >= 0.1);
  CHECK(r.get("speech_r") - r.get("speech_r_control") >= 0.05);
  // Emotion: in range (see the note above), the data's classifier perfect on the data.
  CHECK(r.get("emotion_accuracy_truth") >= 0.9);
  for (const char* k : {"emotion_accuracy", "emotion_accuracy_posture"}) CHECK(r.get(k) >= 0);
  fs::remove_all(dir);
}
