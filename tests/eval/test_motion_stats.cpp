// Motion statistics on motions and sounds with known answers.
#include <catch2/catch.hpp>
#include <cmath>

#include "eval/motion_stats.hpp"
#include "eval/score.hpp"
#include "tensor/error.hpp"

using Catch::Detail::Approx;

namespace {

// Hips fixed, one hand moving along x as `x(t)`, at `fps`.
template <class F>
dg::JointPositions hand_motion(double fps, int64_t frames, F x) {
  dg::JointPositions p;
  p.fps = fps;
  p.frames = frames;
  p.joints = 2;
  p.names = {"Hips", "RightHand"};
  p.group = {dg::joint_group_of("Hips", true), dg::joint_group_of("RightHand", false)};
  for (int64_t t = 0; t < frames; ++t) {
    p.positions.push_back(dg::Vec3(0, 90, 0));
    p.positions.push_back(dg::Vec3(x(t / fps), 120, 0));
  }
  return p;
}

}  // namespace

TEST_CASE("joint_group_of: the ZeroEGGS names", "[eval]") {
  using G = dg::JointGroup;
  CHECK(dg::joint_group_of("Hips", true) == int(G::Root));
  CHECK(dg::joint_group_of("Spine2", false) == int(G::Spine));
  CHECK(dg::joint_group_of("Neck1", false) == int(G::Head));
  CHECK(dg::joint_group_of("Head", false) == int(G::Head));
  CHECK(dg::joint_group_of("LeftShoulder", false) == int(G::Arms));
  CHECK(dg::joint_group_of("RightForeArm", false) == int(G::Arms));
  CHECK(dg::joint_group_of("LeftHand", false) == int(G::Hands));
  CHECK(dg::joint_group_of("RightHandIndex2", false) == int(G::Hands));
  CHECK(dg::joint_group_of("HeadEnd", false) == -1);
  CHECK(dg::joint_group_of("LeftUpLeg", false) == -1);
}

TEST_CASE("group_stats: constant speed, a known acceleration, the speed histogram", "[eval]") {
  const dg::JointPositions p = hand_motion(60, 61, [](double t) { return 32 * t; });
  const dg::GroupStats s = dg::group_stats(p);
  const int hands = int(dg::JointGroup::Hands), root = int(dg::JointGroup::Root);
  CHECK(s.speed[hands] == Approx(32));
  CHECK(s.acceleration[hands] == Approx(0).margin(1e-6));
  CHECK(s.speed[root] == Approx(0).margin(1e-12));
  CHECK(s.histogram[hands][6] == 60);  // 32 cm/s falls in [30, 35)
  const dg::GroupStats a = dg::group_stats(hand_motion(60, 61, [](double t) { return 0.5 * 100 * t * t; }));
  CHECK(a.acceleration[hands] == Approx(100).epsilon(1e-6));
}

TEST_CASE("hellinger: 0 for the same shape, 1 for disjoint, a known value between", "[eval]") {
  CHECK(dg::hellinger({1, 2, 3}, {2, 4, 6}) == Approx(0).margin(1e-7));
  CHECK(dg::hellinger({1, 0}, {0, 1}) == Approx(1));
  CHECK(dg::hellinger({1, 0}, {1, 1}) == Approx(std::sqrt(1 - std::sqrt(0.5))));
  CHECK_THROWS_AS(dg::hellinger({0, 0}, {1, 1}), dg::Error);
}

TEST_CASE("beat_consistency: exp(-d^2 / 2 sigma^2) per onset", "[eval]") {
  CHECK(dg::beat_consistency({1, 2, 3}, {1, 2, 3}) == Approx(1));
  CHECK(dg::beat_consistency({1.1}, {0.5, 1.0}) == Approx(std::exp(-0.5)));
  CHECK(std::isnan(dg::beat_consistency({}, {1.0})));
}

TEST_CASE("motion_beats: the speed minima of an oscillating hand are its turning points", "[eval]") {
  // x = 20 sin(2π·1 Hz·t): speed minima at t = 0.25, 0.75, 1.25, ...
  const dg::JointPositions p = hand_motion(60, 181, [](double t) { return 20 * std::sin(2 * M_PI * t); });
  const std::vector<double> beats = dg::motion_beats(p);
  REQUIRE(beats.size() == 6);
  for (size_t k = 0; k < beats.size(); ++k) CHECK(beats[k] == Approx(0.25 + 0.5 * k).margin(1.0 / 60));
}

TEST_CASE("speech_onsets: the starts of tone bursts after silence", "[eval]") {
  const int rate = 16000;
  std::vector<float> s(3 * rate, 0.0f);
  const double starts[] = {0.5, 1.2, 2.0};
  for (double t0 : starts)
    for (int i = 0; i < rate / 4; ++i)
      s[static_cast<size_t>(t0 * rate) + i] = static_cast<float>(0.3 * std::sin(2 * M_PI * 220 * i / rate));
  const std::vector<double> on = dg::speech_onsets(s, rate);
  REQUIRE(on.size() == 3);
  for (int k = 0; k < 3; ++k) CHECK(on[k] == Approx(starts[k]).margin(0.03));
}

TEST_CASE("mean_pose_distance and score_sets: MSE, diversity and matching by name", "[eval]") {
  auto motion = [](const std::string& name, double x, double feature) {
    dg::ScoredMotion m;
    m.name = name;
    m.features = dg::FeatureMatrix::Constant(10, 3, feature);
    m.rotations = dg::FeatureMatrix::Zero(10, 6);
    for (int t = 0; t < 10; ++t) m.rotations(t, t % 6) = 0.1 * t;  // some spread for the covariance
    m.has_positions = true;
    m.positions_20 = hand_motion(20, 10, [x](double) { return x; });
    m.groups = dg::group_stats(m.positions_20);
    return m;
  };
  CHECK(dg::mean_pose_distance(motion("a", 0, 0).positions_20, motion("a", 6, 0).positions_20) == Approx(3));
  std::vector<dg::ScoredMotion> real = {motion("a", 0, 1), motion("b", 0, 1)};
  real[0].emotion = "Happy";
  real[1].emotion = "Sad";
  real[0].features(0, 0) = 1.5;  // the feature sets need a spread too
  real[1].features(1, 1) = 0.5;
  // "a" twice (two seeds, 4 cm apart), "b" once.
  std::vector<dg::ScoredMotion> gen = {motion("a", 0, 3), motion("a", 4, 3), motion("b", 0, 2)};
  gen[2].features(0, 2) = 2.5;
  const dg::ScoreReport r = dg::score_sets(real, gen, {});
  // a: (3 − 1)² everywhere except the one 1.5 entry; b: (2 − 1)² except two entries.
  const double mse_a = (29 * 4 + 1.5 * 1.5) / 30.0;
  const double mse_b = (28 * 1 + 1.5 * 1.5 + 1.5 * 1.5) / 30.0;
  CHECK(r.get("mse.Happy") == Approx(mse_a));
  CHECK(r.get("mse.Sad") == Approx(mse_b));
  CHECK(r.get("mse") == Approx((2 * mse_a + mse_b) / 3));
  CHECK(r.get("diversity") == Approx(2));  // 4 cm for one of two joints
  CHECK(r.get("diversity_speeches") == 1);
  CHECK(r.get("fgd_features") > 0);
  // The same 10 rotation frames, twice (real) and three times (generated): equal means, and
  // covariances 2S/19 and 3S/29 of the block's scatter S, so FD = Tr(S)·(√(3/29) − √(2/19))².
  const dg::FeatureMatrix block = real[0].rotations;
  const double scatter = (block.rowwise() - block.colwise().mean()).squaredNorm();
  CHECK(r.get("fgd_rotations") == Approx(scatter * std::pow(std::sqrt(3.0 / 29) - std::sqrt(2.0 / 19), 2)).epsilon(1e-6));
  CHECK(r.get("generated") == 3);

  std::vector<dg::ScoredMotion> stray = {motion("c", 0, 0)};
  CHECK_THROWS_WITH(dg::score_sets(real, stray, {}), Catch::Contains("'c'"));
  CHECK_THROWS_AS(dg::score_sets({}, gen, {}), dg::Error);
}
