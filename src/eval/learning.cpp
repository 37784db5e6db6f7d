#include "eval/learning.hpp"

#include <cmath>
#include <limits>

#include "data/motion_features.hpp"
#include "eval/frechet.hpp"
#include "eval/pca.hpp"
#include "eval/signal.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The mean of the finite values; NaN when there are none.
double finite_mean(const std::vector<double>& x) {
  double s = 0;
  int64_t n = 0;
  for (double v : x)
    if (std::isfinite(v)) s += v, ++n;
  return n > 0 ? s / static_cast<double>(n) : kNaN;
}

double speech_r(const std::vector<double>& speed, const std::vector<double>& envelope, int window) {
  const size_t n = std::min(speed.size(), envelope.size());
  if (n < 2) return kNaN;
  const std::vector<double> a(speed.begin(), speed.begin() + n), b(envelope.begin(), envelope.begin() + n);
  return pearson_r(centred_moving_average(a, window), centred_moving_average(b, window));
}

FeatureMatrix stack_poses(const std::vector<MeasuredMotion>& motions, const std::string& what) {
  int64_t rows = 0, cols = -1;
  for (const MeasuredMotion& m : motions) {
    rows += m.pose.rows();
    DG_CHECK(cols < 0 || m.pose.cols() == cols, what, ": pose features of different widths");
    cols = m.pose.cols();
  }
  DG_CHECK(rows > 0, what, ": no frames");
  FeatureMatrix x(rows, cols);  // (frames, motion_dim)
  int64_t r = 0;
  for (const MeasuredMotion& m : motions) {
    x.middleRows(r, m.pose.rows()) = m.pose;
    r += m.pose.rows();
  }
  return x;
}

double ratio(double a, double b) { return b > 0 ? a / b : kNaN; }

}  // namespace

MeasuredMotion measure_motion(const Bvh& bvh, const NormStats& stats, const LearningOptions& o, int pose_stride) {
  DG_CHECK(pose_stride >= 1, "measure_motion: bad stride ", pose_stride);
  MeasuredMotion m;
  m.name = bvh.source;
  m.track = body_track(bvh, o.fps);
  const BodyTrack fine = body_track(bvh, o.jerk_fps);
  m.root_acceleration = fine.root_acceleration();
  m.wrist_acceleration = fine.wrist_acceleration();

  MotionFeatureOptions fo;
  fo.fps = o.fps;
  MotionFeatures f = extract_motion_features(bvh, fo);
  DG_CHECK(f.dim == stats.dim(), bvh.source, ": ", f.dim, "-d pose features, but the statistics are ", stats.dim(),
           "-d (another skeleton?)");
  stats.normalize(f.values);
  const int64_t rows = (f.frames + pose_stride - 1) / pose_stride;
  m.pose.resize(rows, f.dim);
  for (int64_t r = 0; r < rows; ++r)
    for (int c = 0; c < f.dim; ++c) m.pose(r, c) = f.at(r * pose_stride, c);
  return m;
}

double LearningReport::get(const std::string& key) const {
  for (const auto& [k, v] : figures)
    if (k == key) return v;
  DG_FAIL("no figure '", key, "' in the learning report");
}

LearningReport evaluate_learning(const LearningData& d, const LearningOptions& o) {
  const int E = static_cast<int>(d.emotions.size());
  DG_CHECK(E >= 1, "learning: no emotions");
  DG_CHECK(!d.train.empty(), "learning: no training clips (the classifier and PCA are fitted on them)");
  DG_CHECK(!d.valid.empty(), "learning: no held-out (valid) clips to compare with");
  DG_CHECK(!d.samples.empty(), "learning: no samples");
  DG_CHECK(d.envelopes.size() == d.valid.size(), "learning: ", d.envelopes.size(), " envelopes for ", d.valid.size(),
           " held-out clips");
  const int V = static_cast<int>(d.valid.size());
  for (const MeasuredMotion& s : d.samples) {
    DG_CHECK(s.clip >= 0 && s.clip < V, s.name, ": sample of clip ", s.clip, ", not one of the ", V, " held-out clips");
    DG_CHECK(s.emotion >= 0 && s.emotion < E, s.name, ": sample of emotion ", s.emotion, " outside the ", E);
  }
  LearningReport rep;
  rep.emotions = d.emotions;
  rep.envelope_source = d.envelope_source;
  auto& out = rep.figures;

  // Speech following.
  const int window = centred_window(o.smooth_seconds, o.fps);
  for (const auto& [key, series] : {std::pair<std::string, std::vector<double> (BodyTrack::*)() const>{
                                        "speech_r", &BodyTrack::wrist_speed},
                                    {"speech_r_height", &BodyTrack::wrist_height}}) {
    std::vector<double> r, r_control, r_truth;
    for (const MeasuredMotion& s : d.samples) {
      const std::vector<double> x = (s.track.*series)();
      r.push_back(speech_r(x, d.envelopes[s.clip], window));
      if (V >= 2) r_control.push_back(speech_r(x, d.envelopes[(s.clip + 1) % V], window));
    }
    for (int c = 0; c < V; ++c) r_truth.push_back(speech_r((d.valid[c].track.*series)(), d.envelopes[c], window));
    out.emplace_back(key, finite_mean(r));
    out.emplace_back(key + "_control", finite_mean(r_control));
    out.emplace_back(key + "_truth", finite_mean(r_truth));
  }

  // Emotion.
  std::vector<std::vector<double>> seg;
  std::vector<int> labels;
  for (const MeasuredMotion& m : d.train) {
    if (m.emotion < 0) continue;
    for (auto& v : track_segments(m.track, o.segments)) seg.push_back(std::move(v)), labels.push_back(m.emotion);
  }
  DG_CHECK(!seg.empty(), "learning: no training clip has one of the model's emotions");
  NearestCentroid clf;
  clf.fit(seg, labels, E);
  rep.confusion.assign(E, std::vector<int>(E, 0));
  const FeatureGroup groups[] = {FeatureGroup::All, FeatureGroup::Posture, FeatureGroup::Amplitude, FeatureGroup::Tempo};
  double correct[4] = {0, 0, 0, 0};
  for (const MeasuredMotion& s : d.samples) {
    const std::vector<double> f = mean_features(track_segments(s.track, o.segments));
    for (int g = 0; g < 4; ++g) {
      const int p = clf.predict(f, groups[g]);
      if (p == s.emotion) correct[g] += 1;
      if (g == 0 && p >= 0) rep.confusion[s.emotion][p] += 1;
    }
  }
  const double n_samples = static_cast<double>(d.samples.size());
  out.emplace_back("emotion_accuracy", correct[0] / n_samples);
  out.emplace_back("emotion_accuracy_posture", correct[1] / n_samples);
  out.emplace_back("emotion_accuracy_amplitude", correct[2] / n_samples);
  out.emplace_back("emotion_accuracy_tempo", correct[3] / n_samples);
  out.emplace_back("emotion_chance", 1.0 / E);
  // The classifier on the held-out recordings: how well the figures can do at best.
  double truth_correct = 0, truth_n = 0;
  for (const MeasuredMotion& m : d.valid) {
    if (m.emotion < 0) continue;
    truth_n += 1;
    if (clf.predict(mean_features(track_segments(m.track, o.segments))) == m.emotion) truth_correct += 1;
  }
  out.emplace_back("emotion_accuracy_truth", truth_n > 0 ? truth_correct / truth_n : kNaN);

  // Distribution.
  const FeatureMatrix train = stack_poses(d.train, "training clips");
  const FeatureMatrix valid = stack_poses(d.valid, "held-out clips");
  const FeatureMatrix gen = stack_poses(d.samples, "samples");
  const Pca pca = fit_pca(train, o.pca_components);
  const FeatureMatrix valid_k = pca.project(valid);
  out.emplace_back("fd", frechet_distance(valid_k, pca.project(gen)));
  out.emplace_back("fd_train_valid", frechet_distance(valid_k, pca.project(train)));
  // Static baselines: the training mean pose of each emotion (and overall) in every frame.
  const Eigen::RowVectorXd overall = train.colwise().mean();
  std::vector<Eigen::RowVectorXd> by_emotion(E, overall);
  {
    std::vector<Eigen::RowVectorXd> sum(E, Eigen::RowVectorXd::Zero(train.cols()));
    std::vector<int64_t> count(E, 0);
    for (const MeasuredMotion& m : d.train)
      if (m.emotion >= 0) sum[m.emotion] += m.pose.colwise().sum(), count[m.emotion] += m.pose.rows();
    for (int e = 0; e < E; ++e)
      if (count[e] > 0) by_emotion[e] = sum[e] / static_cast<double>(count[e]);
  }
  FeatureMatrix static_emotion(valid.rows(), valid.cols()), mean_pose(valid.rows(), valid.cols());
  int64_t row = 0;
  for (const MeasuredMotion& m : d.valid)
    for (int64_t t = 0; t < m.pose.rows(); ++t, ++row) {
      static_emotion.row(row) = m.emotion >= 0 ? by_emotion[m.emotion] : overall;
      mean_pose.row(row) = overall;
    }
  out.emplace_back("fd_static_emotion", frechet_distance(valid_k, pca.project(static_emotion)));
  out.emplace_back("fd_mean_pose", frechet_distance(valid_k, pca.project(mean_pose)));
  out.emplace_back("fd_pca_components", pca.k());

  // Jerk and speed.
  auto mean_over = [](const std::vector<MeasuredMotion>& ms, auto value) {
    double s = 0;
    for (const MeasuredMotion& m : ms) s += value(m);
    return s / static_cast<double>(ms.size());
  };
  const double root_s = mean_over(d.samples, [](const MeasuredMotion& m) { return m.root_acceleration; });
  const double root_t = mean_over(d.valid, [](const MeasuredMotion& m) { return m.root_acceleration; });
  const double wrist_s = mean_over(d.samples, [](const MeasuredMotion& m) { return m.wrist_acceleration; });
  const double wrist_t = mean_over(d.valid, [](const MeasuredMotion& m) { return m.wrist_acceleration; });
  out.emplace_back("jerk_root_sample", root_s);
  out.emplace_back("jerk_root_truth", root_t);
  out.emplace_back("jerk_root_ratio", ratio(root_s, root_t));
  out.emplace_back("jerk_wrist_sample", wrist_s);
  out.emplace_back("jerk_wrist_truth", wrist_t);
  out.emplace_back("jerk_wrist_ratio", ratio(wrist_s, wrist_t));
  auto speed = [](const MeasuredMotion& m) { return mean_of(m.track.wrist_speed()); };
  const double speed_s = mean_over(d.samples, speed), speed_t = mean_over(d.valid, speed);
  out.emplace_back("wrist_speed_sample", speed_s);
  out.emplace_back("wrist_speed_truth", speed_t);
  out.emplace_back("wrist_speed_ratio", ratio(speed_s, speed_t));

  out.emplace_back("samples", n_samples);
  out.emplace_back("valid_clips", V);
  out.emplace_back("train_clips", static_cast<double>(d.train.size()));
  out.emplace_back("train_segments", static_cast<double>(seg.size()));
  return rep;
}

DG_NAMESPACE_END
