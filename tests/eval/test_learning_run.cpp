// `dg-eval learning` end to end on a tiny synthetic dataset and a random (untrained) model: the
// figures exist and are in range, the recordings themselves pass (they follow their speech and
// show their emotion), and an untrained model's samples do not beat the recordings.
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "../apps/run_program.hpp"
#include "learning_eval.hpp"
#include "learning_fixture.hpp"

namespace fs = std::filesystem;

namespace {

using dgtest::LearningInputs;
const LearningInputs& inputs() { return dgtest::learning_inputs(); }

dg::LearningRunOptions quick_options() {
  dg::LearningRunOptions o;
  o.settings.sampler.kind = dg::SamplerKind::Ddim;
  o.settings.sampler.steps = 2;
  o.settings.progress = false;
  return o;
}

}  // namespace

TEST_CASE("run_learning_eval: every figure, in range, the recordings follow their speech and emotion", "[eval]") {
  const LearningInputs& in = inputs();
  const dg::SamplingModel model = dg::load_sampling_model(in.checkpoint);
  dg::LearningRunOptions o = quick_options();
  o.out_dir = in.dir + "/samples";
  const dg::LearningReport r = dg::run_learning_eval(model, in.dataset, o);

  // 6 held-out clips x 6 emotions, written where asked.
  CHECK(r.get("samples") == 36);
  CHECK(r.get("valid_clips") == 6);
  CHECK(r.get("train_clips") == 6);
  int bvhs = 0;
  for (const auto& e : fs::directory_iterator(o.out_dir)) bvhs += e.path().extension() == ".bvh";
  CHECK(bvhs == 36);
  CHECK(r.envelope_source == "waveform rms");

  for (const char* k : {"speech_r", "speech_r_control", "speech_r_truth", "speech_r_height", "speech_r_height_control",
                        "speech_r_height_truth"}) {
    INFO(k);
    CHECK(std::isfinite(r.get(k)));
    CHECK(std::abs(r.get(k)) <= 1);
  }
  // The synthetic gestures are driven by the loudness envelope.
  CHECK(r.get("speech_r_truth") > 0.5);
  for (const char* k : {"emotion_accuracy", "emotion_accuracy_posture", "emotion_accuracy_amplitude",
                        "emotion_accuracy_tempo", "emotion_accuracy_truth"}) {
    INFO(k);
    CHECK(r.get(k) >= 0);
    CHECK(r.get(k) <= 1);
  }
  CHECK(r.get("emotion_chance") == Approx(1.0 / 6));
  // The held-out recordings are recognised (each style has its own posture, amplitude, tempo).
  CHECK(r.get("emotion_accuracy_truth") >= 5.0 / 6);
  int confusion_total = 0;
  for (const auto& row : r.confusion)
    for (int n : row) confusion_total += n;
  CHECK(confusion_total == 36);

  // Distances: the other recordings are closer to the held-out ones than a frozen mean pose.
  for (const char* k : {"fd", "fd_train_valid", "fd_static_emotion", "fd_mean_pose"}) {
    INFO(k);
    CHECK(std::isfinite(r.get(k)));
    CHECK(r.get(k) >= 0);
  }
  CHECK(r.get("fd_train_valid") < r.get("fd_mean_pose"));
  CHECK(r.get("fd_static_emotion") < r.get("fd_mean_pose"));
  CHECK(r.get("fd_pca_components") == 16);
  for (const char* k : {"jerk_root_truth", "jerk_wrist_truth", "jerk_wrist_sample", "wrist_speed_truth"}) {
    INFO(k);
    CHECK(r.get(k) > 0);
  }
  CHECK(std::isfinite(r.get("jerk_wrist_ratio")));
  // The recordings move; their wrists travel (synthetic data: 10-90 cm/s).
  CHECK(r.get("wrist_speed_truth") > 5);
}

TEST_CASE("dg-eval learning: key=value table, atomic JSON, no temporary folder left, clear errors", "[eval]") {
  const LearningInputs& in = inputs();
  const std::string json = in.dir + "/learning.json";
  fs::remove(json);
  // The samples go to a temporary folder under TMPDIR (inherited by the program), removed after.
  const std::string tmp = in.dir + "/tmp";
  fs::create_directories(tmp);
  setenv("TMPDIR", tmp.c_str(), 1);
  const auto r = dgtest::run_program("dg-eval", "learning --checkpoint " + in.checkpoint + " --dataset " + in.dataset +
                                                    " --sampler ddim --steps 2 --no-progress --max-clips 2 --json " + json);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* k : {"speech_r=", "speech_r_control=", "speech_r_truth=", "emotion_accuracy=",
                        "emotion_accuracy_posture=", "emotion_accuracy_amplitude=", "emotion_accuracy_tempo=", "fd=",
                        "fd_train_valid=", "fd_static_emotion=", "fd_mean_pose=", "jerk_root_ratio=",
                        "jerk_wrist_ratio=", "confusion.Happy="})
    CHECK_THAT(r.output, Catch::Contains(std::string("\n") + k) || Catch::StartsWith(k));
  CHECK_THAT(r.output, Catch::Contains("samples=12"));
  const std::string j = dgtest::read_text(json);
  CHECK_THAT(j, Catch::StartsWith("{\"speech_r\": "));
  CHECK_THAT(j, Catch::Contains("\"confusion\": {\"emotions\": [\"Happy\""));
  CHECK_THAT(j, Catch::EndsWith("]]}}\n"));
  CHECK(fs::is_empty(tmp));
  if (std::system("/usr/bin/python3 -c 'import json' >/dev/null 2>&1") == 0)
    CHECK(std::system(("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' " + json).c_str()) == 0);

  // Errors: a missing dataset, a dataset that is not one, a bad flag. No JSON is written.
  fs::remove(json);
  const auto missing = dgtest::run_program("dg-eval", "learning --checkpoint " + in.checkpoint +
                                                          " --dataset " + in.dir + "/nope.h5 --json " + json);
  CHECK(missing.exit_code != 0);
  CHECK_THAT(missing.output, Catch::Contains("nope.h5"));
  const auto not_dataset = dgtest::run_program("dg-eval", "learning --checkpoint " + in.checkpoint + " --dataset " +
                                                              in.checkpoint + " --json " + json);
  CHECK(not_dataset.exit_code != 0);
  CHECK_THAT(not_dataset.output, Catch::Contains("not a deepgesture dataset"));
  const auto bad_flag = dgtest::run_program("dg-eval", "learning --checkpoint " + in.checkpoint + " --dataset " +
                                                           in.dataset + " --steps 0");
  CHECK(bad_flag.exit_code != 0);
  CHECK_THAT(bad_flag.output, Catch::Contains("--steps"));
  CHECK(!fs::exists(json));
}
