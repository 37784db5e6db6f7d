#include "eval/score.hpp"

#include <cmath>

#include "data/motion_features.hpp"
#include "eval/body_track.hpp"
#include "eval/frechet.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

FeatureMatrix stack(const std::vector<ScoredMotion>& ms, FeatureMatrix ScoredMotion::*field) {
  int64_t rows = 0, cols = 0;
  for (const ScoredMotion& m : ms) rows += (m.*field).rows(), cols = (m.*field).cols();
  FeatureMatrix x(rows, cols);
  int64_t r = 0;
  for (const ScoredMotion& m : ms) {
    DG_CHECK((m.*field).cols() == cols, m.name, ": ", (m.*field).cols(), "-d features beside ", cols, "-d ones");
    x.middleRows(r, (m.*field).rows()) = m.*field;
    r += (m.*field).rows();
  }
  return x;
}

double finite_mean(const std::vector<double>& x) {
  double s = 0;
  int64_t n = 0;
  for (double v : x)
    if (std::isfinite(v)) s += v, ++n;
  return n ? s / static_cast<double>(n) : kNaN;
}

JointPositions decimate(const JointPositions& p, double fps) {
  const int stride = std::max(1, static_cast<int>(std::lround(p.fps / fps)));
  JointPositions d = p;
  d.fps = p.fps / stride;
  d.frames = (p.frames + stride - 1) / stride;
  d.positions.resize(static_cast<size_t>(d.frames) * p.joints);
  for (int64_t t = 0; t < d.frames; ++t)
    for (int j = 0; j < p.joints; ++j) d.positions[t * p.joints + j] = p.at(t * stride, j);
  return d;
}

}  // namespace

double ScoreReport::get(const std::string& key) const {
  for (const auto& [k, v] : figures)
    if (k == key) return v;
  DG_FAIL("no figure '", key, "' in the score");
}

ScoredMotion score_bvh(const Bvh& bvh, const std::string& name, const std::vector<double>& onsets,
                       const ScoreOptions& o) {
  ScoredMotion s;
  s.name = name;
  MotionFeatureOptions fo;
  fo.fps = o.fps;
  MotionFeatures f = extract_motion_features(bvh, fo);
  if (o.stats) {
    DG_CHECK(o.stats->dim() == f.dim, bvh.source, ": ", f.dim, "-d features but the statistics are ", o.stats->dim(),
             "-d");
    o.stats->normalize(f.values);
  }
  s.features = Eigen::Map<const FeatureMatrix>(f.values.data(), f.frames, f.dim);

  const Motion m = motion_at_rate(bvh, o.fps);
  const EulerOrder zyx = EulerOrder::parse("zyx");
  s.rotations.resize(m.frames, 3 * m.joints());
  for (int64_t t = 0; t < m.frames; ++t)
    for (int j = 0; j < m.joints(); ++j) {
      const Vec3 e = quat_to_euler(m.rot(t, j), zyx);
      for (int a = 0; a < 3; ++a) s.rotations(t, 3 * j + a) = e[a];
    }

  const JointPositions p = joint_positions(bvh);
  s.has_positions = true;
  s.groups = group_stats(p);
  s.positions_20 = decimate(p, o.fps);
  if (!onsets.empty()) s.beat_consistency = beat_consistency(onsets, motion_beats(p));
  return s;
}

ScoredMotion score_features(const FeatureMatrix& raw, const std::string& name, const ScoreOptions& o) {
  DG_CHECK(raw.rows() >= 1, name, ": no frames");
  DG_CHECK(raw.allFinite(), name, ": non-finite values");
  ScoredMotion s;
  s.name = name;
  s.features = raw;
  if (o.stats) {
    DG_CHECK(o.stats->dim() == raw.cols(), name, ": ", raw.cols(), "-d features but the statistics are ",
             o.stats->dim(), "-d");
    o.stats->normalize(s.features.data(), s.features.rows());
  }
  return s;
}

ScoreReport score_sets(const std::vector<ScoredMotion>& real, const std::vector<ScoredMotion>& gen,
                       const ScoreOptions& o, const FeatureMatrix* enc_real, const FeatureMatrix* enc_gen) {
  DG_CHECK(!real.empty(), "no real motions to compare with");
  DG_CHECK(!gen.empty(), "no generated motions to score");
  std::map<std::string, const ScoredMotion*> by_name;
  for (const ScoredMotion& r : real) {
    DG_CHECK(by_name.emplace(r.name, &r).second, "two real motions are named '", r.name, "'");
  }
  for (const ScoredMotion& g : gen)
    DG_CHECK(by_name.count(g.name), "the generated motion '", g.name, "' has no real motion of the same name");
  ScoreReport rep;
  auto& out = rep.figures;
  rep.notes.emplace_back("features_space", o.stats ? "normalised" : "raw");

  // FGD per space.
  out.emplace_back("fgd_features", frechet_distance(fit_gaussian(stack(real, &ScoredMotion::features), "real features"),
                                                    fit_gaussian(stack(gen, &ScoredMotion::features), "generated features")));
  bool rotations = true, positions = true;
  for (const auto* set : {&real, &gen})
    for (const ScoredMotion& m : *set) rotations &= m.rotations.rows() > 0, positions &= m.has_positions;
  if (rotations)
    out.emplace_back("fgd_rotations",
                     frechet_distance(fit_gaussian(stack(real, &ScoredMotion::rotations), "real rotations"),
                                      fit_gaussian(stack(gen, &ScoredMotion::rotations), "generated rotations")));
  if (enc_real && enc_gen)
    out.emplace_back("fgd_encoder", frechet_distance(fit_gaussian(*enc_real, "real embeddings"),
                                                     fit_gaussian(*enc_gen, "generated embeddings")));

  // MSE (eq. 9) against the real motion of the same speech, per emotion of the real motion.
  std::vector<double> mse;
  std::map<std::string, std::vector<double>> mse_by_emotion;
  for (const ScoredMotion& g : gen) {
    const ScoredMotion& r = *by_name.at(g.name);
    DG_CHECK(r.features.cols() == g.features.cols(), g.name, ": ", g.features.cols(), "-d generated features, ",
             r.features.cols(), "-d real ones");
    const int64_t n = std::min(r.features.rows(), g.features.rows());
    const double e = (g.features.topRows(n) - r.features.topRows(n)).squaredNorm() / static_cast<double>(n * r.features.cols());
    mse.push_back(e);
    const std::string emotion = !r.emotion.empty() ? r.emotion : g.emotion;
    if (!emotion.empty()) mse_by_emotion[emotion].push_back(e);
  }
  out.emplace_back("mse", finite_mean(mse));
  for (const auto& [emotion, v] : mse_by_emotion) out.emplace_back("mse." + emotion, finite_mean(v));

  // Motion statistics per joint group.
  if (positions) {
    GroupStats sr, sg;
    for (const ScoredMotion& m : real) sr.add(m.groups);
    for (const ScoredMotion& m : gen) sg.add(m.groups);
    for (int g = 0; g < kJointGroups; ++g) {
      const std::string name = joint_group_name(static_cast<JointGroup>(g));
      out.emplace_back("speed." + name + ".real", sr.speed[g]);
      out.emplace_back("speed." + name + ".generated", sg.speed[g]);
      out.emplace_back("accel." + name + ".real", sr.acceleration[g]);
      out.emplace_back("accel." + name + ".generated", sg.acceleration[g]);
      double total_r = 0, total_g = 0;
      for (double c : sr.histogram[g]) total_r += c;
      for (double c : sg.histogram[g]) total_g += c;
      out.emplace_back("hellinger." + name, total_r > 0 && total_g > 0 ? hellinger(sr.histogram[g], sg.histogram[g]) : kNaN);
    }
    std::vector<double> bc_r, bc_g;
    for (const ScoredMotion& m : real) bc_r.push_back(m.beat_consistency);
    for (const ScoredMotion& m : gen) bc_g.push_back(m.beat_consistency);
    const double br = finite_mean(bc_r), bg = finite_mean(bc_g);
    if (std::isfinite(br) || std::isfinite(bg)) {
      out.emplace_back("beat_consistency.real", br);
      out.emplace_back("beat_consistency.generated", bg);
    }
    // Diversity: generated motions sharing a speech.
    std::map<std::string, std::vector<const ScoredMotion*>> same_speech;
    for (const ScoredMotion& g : gen) same_speech[g.name].push_back(&g);
    std::vector<double> div;
    for (const auto& [name, ms] : same_speech) {
      if (ms.size() < 2) continue;
      std::vector<double> pairs;
      for (size_t i = 0; i < ms.size(); ++i)
        for (size_t j = i + 1; j < ms.size(); ++j) pairs.push_back(mean_pose_distance(ms[i]->positions_20, ms[j]->positions_20));
      div.push_back(finite_mean(pairs));
    }
    if (!div.empty()) {
      out.emplace_back("diversity", finite_mean(div));
      out.emplace_back("diversity_speeches", static_cast<double>(div.size()));
    }
  }
  out.emplace_back("real", static_cast<double>(real.size()));
  out.emplace_back("generated", static_cast<double>(gen.size()));
  return rep;
}

DG_NAMESPACE_END
