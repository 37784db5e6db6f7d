// The fixes serve real data: the quick-start model trained on one real ZeroEGGS take alone
// (../shared/fixtures/zeggs_take, 69 s at 30 fps) and sampled by dg-sample, with its default
// settings, on that take's own speech reproduces the take's gestures: the sampled wrist speed
// follows the recorded one through the take and moves about as much. The take is read where it
// lies (its licence forbids copying it); the test skips without it.
#include <catch2/catch.hpp>

#include <filesystem>
#include <iostream>
#include <string>

#include "../apps/run_program.hpp"
#include "../apps/sample_fixture.hpp"
#include "eval/body_track.hpp"
#include "eval/signal.hpp"

namespace fs = std::filesystem;

TEST_CASE("a model trained on one real take reproduces its gestures from its speech", "[eval][learning][real]") {
  const std::string take = std::string(DG_FIXTURES_DIR) + "/zeggs_take", stem = "067_Speech_2_x_1_0";
  if (!fs::exists(take + "/" + stem + ".bvh") || !fs::exists(take + "/" + stem + ".wav")) {
    WARN("skipped: the real take " << take << "/" << stem << ".{bvh,wav} is not there (../shared/fixtures)");
    return;
  }
  const std::string dir = dgtest::scratch_dir("real_take_" + std::to_string(getpid()));
  const std::string dataset = dir + "/take.h5", steps = "2000";
  const dgtest::ProgramResult prepare =
      dgtest::run_program("dg-prepare", take + " --styles Speech -o " + dataset);  // the style is "Speech"
  INFO(prepare.output);
  REQUIRE(prepare.exit_code == 0);
  const dgtest::ProgramResult train = dgtest::run_program(
      "dg-train", "--config " + std::string(DG_SOURCE_DIR) + "/configs/quickstart.yaml --set data.dataset=" + dataset +
                      " --set \"model.styles=[Speech]\" --set train.output_dir=" + dir + "/run --set train.steps=" +
                      steps + " --set train.val_every=0 --set train.checkpoint_every=" + steps);
  INFO(train.output);
  REQUIRE(train.exit_code == 0);
  const std::string sampled = dir + "/sampled.bvh";
  const dgtest::ProgramResult sample =
      dgtest::run_program("dg-sample", "--checkpoint " + dir + "/run/ckpt-0000" + steps + ".h5 --audio " + take + "/" +
                                           stem + ".wav --emotion Speech --out " + sampled + " --no-progress");
  INFO(sample.output);
  REQUIRE(sample.exit_code == 0);

  // Wrist speed relative to the hips at 20 fps, smoothed over 0.55 s, as dg-eval measures it.
  constexpr double kFps = 20;
  const std::vector<double> recorded = dg::body_track(dg::read_bvh(take + "/" + stem + ".bvh"), kFps).wrist_speed();
  std::vector<double> generated = dg::body_track(dg::read_bvh(sampled), kFps).wrist_speed();
  REQUIRE(std::abs(static_cast<double>(generated.size()) - static_cast<double>(recorded.size())) <= 2);
  const size_t n = std::min(generated.size(), recorded.size());
  const std::vector<double> a(recorded.begin(), recorded.begin() + n), b(generated.begin(), generated.begin() + n);
  const int window = dg::centred_window(0.5, kFps);
  const double r = dg::pearson_r(dg::centred_moving_average(a, window), dg::centred_moving_average(b, window));
  const double ratio = dg::mean_of(b) / dg::mean_of(a);
  std::cout << "real take: wrist speed r " << r << ", mean " << dg::mean_of(b) << " cm/s against " << dg::mean_of(a)
            << " recorded (" << ratio << "x)\n";
  INFO("wrist speed r " << r << ", mean ratio " << ratio);
  CHECK(r >= 0.5);
  CHECK(ratio >= 0.5);
  CHECK(ratio <= 2.0);
  fs::remove_all(dir);
}
