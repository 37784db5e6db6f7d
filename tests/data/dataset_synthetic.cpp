// The synthetic dataset: deterministic, and with the structure later tests rely on.
#include "data/synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "data/audio_io.hpp"
#include "data/bvh.hpp"
#include "data/dataset_file.hpp"
#include "data/motion_features.hpp"
#include "data/word_timings.hpp"
#include "speech_test_util.hpp"

using namespace dg;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// World position of a joint per frame.
std::vector<Vec3> joint_track(const Motion& m, int joint) {
  std::vector<Quat> grot(m.joints());
  std::vector<Vec3> gpos(m.joints()), out;
  for (int64_t t = 0; t < m.frames; ++t) {
    forward_kinematics(m, t, grot.data(), gpos.data());
    out.push_back(gpos[joint]);
  }
  return out;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size(), mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i)
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST_CASE("synthetic: the same seed writes identical files, another seed different ones", "[dataset]") {
  SyntheticOptions o;
  o.train_takes_per_style = 1;
  o.valid_takes_per_style = 0;
  o.seconds = 5;
  const auto a = dg_test::scratch_dir("synthetic_a"), b = dg_test::scratch_dir("synthetic_b"),
             c = dg_test::scratch_dir("synthetic_c");
  REQUIRE(write_synthetic_dataset(a.string(), o) == 6);
  write_synthetic_dataset(b.string(), o);
  o.seed = 2;
  write_synthetic_dataset(c.string(), o);
  for (const char* f : {"train/001_Happy_0.bvh", "train/001_Happy_0.wav", "train/001_Happy_0.words.tsv",
                        "train/081_Angry_0.bvh"}) {
    INFO(f);
    CHECK(slurp(a / f) == slurp(b / f));
    CHECK(slurp(a / f) != slurp(c / f));
  }
  // The files read back: a 60 fps BVH on the ZeroEGGS skeleton, 16 kHz speech, word timings.
  const Bvh bvh = read_bvh((a / "train/021_Sad_0.bvh").string());
  CHECK(bvh.joints.size() == 75);
  CHECK(bvh.fps() == Approx(60).epsilon(1e-3));
  CHECK(bvh.frames == 300);
  CHECK(read_audio((a / "train/021_Sad_0.wav").string()).samples.size() == 80000);
  CHECK(read_word_timings((a / "train/021_Sad_0.words.tsv").string()).size() >= 5);
}

TEST_CASE("synthetic: loudness drives hand and head speed, silence is rest, styles differ", "[dataset]") {
  SyntheticOptions o;
  o.seconds = 20;
  // On the built-in body and, when the fixtures are there, on Geno's stance.
  const bool geno = GENERATE(false, true);
  if (geno) {
    if (dg_test::fixtures_missing("skeleton/Geno_stance.bvh")) return;
    o.skeleton_bvh = dg_test::fixture("skeleton/Geno_stance.bvh");
  }
  INFO((geno ? "Geno stance" : "built-in skeleton"));
  const Motion rest = synthetic_rest_pose(o);
  const int hand = rest.skeleton.require("RightHand"), head = rest.skeleton.require("HeadEnd");
  std::vector<Vec3> mean_hand;
  std::vector<double> mean_speed;
  for (int s = 0; s < 6; ++s) {
    const SyntheticTake t = make_synthetic_take(o, s, 0, rest);
    INFO(synthetic_styles()[s].name);
    REQUIRE(t.motion.frames == 1200);
    const std::vector<Vec3> h = joint_track(t.motion, hand), hd = joint_track(t.motion, head);
    std::vector<double> speed, head_speed, loud;
    double silent_speed = 0, loud_speed = 0;
    int n_silent = 0, n_loud = 0;
    for (int64_t f = 1; f < t.motion.frames; ++f) {
      speed.push_back((h[f] - h[f - 1]).norm() * 60);
      head_speed.push_back((hd[f] - hd[f - 1]).norm() * 60);
      loud.push_back(t.loudness[f]);
      if (t.loudness[f] < 0.01) silent_speed += speed.back(), ++n_silent;
      if (t.loudness[f] > 0.5) loud_speed += speed.back(), ++n_loud;
    }
    CHECK(correlation(speed, loud) > 0.5);
    CHECK(correlation(head_speed, loud) > 0.4);
    REQUIRE(n_silent > 20);
    REQUIRE(n_loud > 20);
    CHECK(silent_speed / n_silent < 0.2 * loud_speed / n_loud);  // rest in silence
    Vec3 m = Vec3::Zero();
    for (const Vec3& p : h) m += p;
    mean_hand.push_back(m / double(h.size()));
    mean_speed.push_back(loud_speed / n_loud);
  }
  // Postures: the mean hand positions of the styles are centimetres apart.
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b) {
      INFO(synthetic_styles()[a].name << " vs " << synthetic_styles()[b].name);
      CHECK((mean_hand[a] - mean_hand[b]).norm() > 2.0);
    }
  // Amplitude and tempo: angry gestures are faster than sad ones.
  CHECK(mean_speed[4] > 3 * mean_speed[1]);
}

TEST_CASE("synthetic: the built-in skeleton works without the shared fixtures", "[dataset]") {
  SyntheticOptions o;  // skeleton_bvh empty
  o.seconds = 5;
  const Motion rest = synthetic_rest_pose(o);
  REQUIRE(rest.joints() == 75);
  const SyntheticTake t = make_synthetic_take(o, 2, 0, rest);
  // Feet near the ground, head well above: a standing body.
  const std::vector<Vec3> foot = joint_track(t.motion, rest.skeleton.require("RightToeBase"));
  const std::vector<Vec3> head = joint_track(t.motion, rest.skeleton.require("Head"));
  CHECK(std::abs(foot[0].y()) < 10);
  CHECK(head[0].y() > 140);
  const MotionFeatures f = extract_motion_features(t.motion);
  CHECK(f.dim == kZeggsMotionDim);
  CHECK(f.frames == 100);
  for (double v : f.values) REQUIRE(std::isfinite(v));
}
