// The synthetic dataset: deterministic, and with the structure later tests rely on.
#include "data/synthetic_dataset.hpp"

#include <algorithm>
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

// A centred moving average over `k` frames (shorter at the ends).
std::vector<double> moving_average(const std::vector<double>& x, int k) {
  std::vector<double> out(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const size_t lo = i >= size_t(k / 2) ? i - k / 2 : 0, hi = std::min(x.size(), i + k / 2 + 1);
    double s = 0;
    for (size_t j = lo; j < hi; ++j) s += x[j];
    out[i] = s / double(hi - lo);
  }
  return out;
}

TEST_CASE("synthetic: the hands follow the speech, rest hangs the arms, styles differ", "[dataset]") {
  SyntheticOptions o;
  o.seconds = 20;
  // On the built-in body and, when the fixtures are there, on Geno's stance (a T-pose rig).
  const bool geno = GENERATE(false, true);
  if (geno) {
    if (dg_test::fixtures_missing("skeleton/Geno_stance.bvh")) return;
    o.skeleton_bvh = dg_test::fixture("skeleton/Geno_stance.bvh");
  }
  INFO((geno ? "Geno stance" : "built-in skeleton"));
  const Motion rest = synthetic_rest_pose(o);
  const int hips = 0, hand = rest.skeleton.require("RightHand"), left = rest.skeleton.require("LeftHand");
  const int shoulder = rest.skeleton.require("RightArm");
  // At rest the arms hang: the hands well below the shoulders, near the hips' height.
  {
    std::vector<Quat> grot(rest.joints());
    std::vector<Vec3> gpos(rest.joints());
    forward_kinematics(rest, 0, grot.data(), gpos.data());
    CHECK(gpos[shoulder].y() - gpos[hand].y() > 35);
    CHECK(std::abs(gpos[hand].y() - gpos[hips].y()) < 25);
  }
  std::vector<Vec3> mean_hand;
  std::vector<double> mean_speed, r_speech;
  for (int s = 0; s < 6; ++s) {
    const SyntheticTake t = make_synthetic_take(o, s, 0, rest);
    INFO(synthetic_styles()[s].name);
    REQUIRE(t.motion.frames == 1200);
    const std::vector<Vec3> h = joint_track(t.motion, hand), l = joint_track(t.motion, left),
                            root = joint_track(t.motion, hips);
    // Wrist speed relative to the hips at 20 fps against the speech envelope, both smoothed
    // over 0.5 s: what `dg-eval learning` measures.
    std::vector<double> speed, loud;
    for (int64_t f = 3; f < t.motion.frames; f += 3) {
      const Vec3 dr = (h[f] - root[f]) - (h[f - 3] - root[f - 3]), dl = (l[f] - root[f]) - (l[f - 3] - root[f - 3]);
      speed.push_back(0.5 * (dr.norm() + dl.norm()) * 20);
      loud.push_back(t.loudness[f]);
    }
    r_speech.push_back(correlation(moving_average(speed, 11), moving_average(loud, 11)));
    CHECK(r_speech.back() > 0.2);
    Vec3 m = Vec3::Zero();
    for (const Vec3& p : h) m += p;
    mean_hand.push_back(m / double(h.size()));
    double sum = 0;
    for (double v : speed) sum += v;
    mean_speed.push_back(sum / speed.size());
  }
  double r_mean = 0;
  for (double r : r_speech) r_mean += r / 6;
  CHECK(r_mean > 0.45);  // a recorded ZeroEGGS take gives 0.64 by the same measure
  // Postures: the mean hand positions of the styles are centimetres apart.
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b) {
      INFO(synthetic_styles()[a].name << " vs " << synthetic_styles()[b].name);
      CHECK((mean_hand[a] - mean_hand[b]).norm() > 2.0);
    }
  // Amplitude and tempo: angry gestures are much faster than sad ones, happy than old.
  CHECK(mean_speed[4] > 3 * mean_speed[1]);
  CHECK(mean_speed[0] > 2 * mean_speed[3]);
}

TEST_CASE("synthetic: the voice alone does not name the emotion", "[dataset]") {
  // Every pair of styles shares pitches and speaking rates among its takes: a model has to
  // take the emotion from its label, not from the voice.
  SyntheticOptions o;
  o.seconds = 5;
  const Motion rest = synthetic_rest_pose(o);
  std::vector<double> lo_pitch(6, 1e9), hi_pitch(6, 0), lo_rate(6, 1e9), hi_rate(6, 0);
  for (int s = 0; s < 6; ++s)
    for (int k = 0; k < 10; ++k) {
      const SyntheticTake t = make_synthetic_take(o, s, k, rest);
      CHECK(std::abs(t.pitch / synthetic_styles()[s].pitch - 1) <= 0.12 + 1e-12);
      lo_pitch[s] = std::min(lo_pitch[s], t.pitch), hi_pitch[s] = std::max(hi_pitch[s], t.pitch);
      lo_rate[s] = std::min(lo_rate[s], t.speech_rate), hi_rate[s] = std::max(hi_rate[s], t.speech_rate);
    }
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b) {
      INFO(synthetic_styles()[a].name << " vs " << synthetic_styles()[b].name);
      CHECK(std::max(lo_pitch[a], lo_pitch[b]) < std::min(hi_pitch[a], hi_pitch[b]));  // the ranges overlap
    }
  // Speaking rates overlap between neighbouring styles (slow Sad still speaks slower than Angry).
  CHECK(std::max(lo_rate[1], lo_rate[3]) < std::min(hi_rate[1], hi_rate[3]));
  CHECK(std::max(lo_rate[0], lo_rate[4]) < std::min(hi_rate[0], hi_rate[4]));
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
