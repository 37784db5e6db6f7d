#include "eval/emotion_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "eval/signal.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

constexpr int kPostureDims = 6 * 13;
constexpr int kAmplitudeDims = 4;
constexpr int kTempoDims = 2;
constexpr int kDims = kPostureDims + kAmplitudeDims + kTempoDims;
constexpr double kMinHz = 0.25, kMaxHz = 8.0;

// The frequency (Hz) where the summed power spectrum of the de-meaned series peaks within
// [kMinHz, kMaxHz]; the DFT is evaluated on a grid 4x finer than the segment's own resolution.
double dominant_frequency(const std::vector<std::vector<double>>& series, double fps) {
  const int64_t n = static_cast<int64_t>(series[0].size());
  if (n < 4) return 0;
  const double df = fps / (4.0 * n);
  double best = 0, best_power = -1;
  for (double f = kMinHz; f <= std::min(kMaxHz, fps / 2); f += df) {
    double power = 0;
    for (const auto& s : series) {
      const double m = mean_of(s);
      std::complex<double> acc = 0;
      for (int64_t t = 0; t < n; ++t) acc += (s[t] - m) * std::polar(1.0, -2 * M_PI * f * t / fps);
      power += std::norm(acc);
    }
    if (power > best_power) best_power = power, best = f;
  }
  return best;
}

double sign_change_rate(const std::vector<double>& v, double fps) {
  const std::vector<double> s = centred_moving_average(v, 3);
  int64_t changes = 0, prev = 0;
  for (double x : s) {
    const int sign = x > 0 ? 1 : (x < 0 ? -1 : 0);
    if (sign != 0) {
      if (prev != 0 && sign != prev) ++changes;
      prev = sign;
    }
  }
  return s.size() > 1 ? changes * fps / static_cast<double>(s.size() - 1) : 0.0;
}

}  // namespace

const char* feature_group_name(FeatureGroup g) {
  switch (g) {
    case FeatureGroup::All: return "all";
    case FeatureGroup::Posture: return "posture";
    case FeatureGroup::Amplitude: return "amplitude";
    case FeatureGroup::Tempo: return "tempo";
  }
  return "?";
}

GroupRange feature_group_range(FeatureGroup g) {
  switch (g) {
    case FeatureGroup::Posture: return {0, kPostureDims};
    case FeatureGroup::Amplitude: return {kPostureDims, kPostureDims + kAmplitudeDims};
    case FeatureGroup::Tempo: return {kPostureDims + kAmplitudeDims, kDims};
    case FeatureGroup::All: break;
  }
  return {0, kDims};
}

std::vector<double> segment_features(const BodyTrack& b, int64_t begin, int64_t end) {
  DG_CHECK(0 <= begin && begin < end && end <= b.frames, "segment_features: bad range [", begin, ", ", end, ") of ",
           b.frames, " frames");
  const int64_t n = end - begin;
  const size_t P = posture_joints().size();
  DG_CHECK(static_cast<int>(6 * P) == kPostureDims, "internal: posture joint count");
  std::vector<double> f(kDims, 0.0);
  for (int64_t t = begin; t < end; ++t)
    for (size_t c = 0; c < 6 * P; ++c) f[c] += b.posture[t * 6 * P + c] / static_cast<double>(n);

  // Wrists relative to the hips: (hand, axis) series over the segment.
  std::vector<std::vector<double>> rel(6, std::vector<double>(static_cast<size_t>(n)));
  for (int64_t t = begin; t < end; ++t) {
    const Vec3 l = b.left_wrist[t] - b.hips[t], r = b.right_wrist[t] - b.hips[t];
    for (int a = 0; a < 3; ++a) rel[a][t - begin] = l[a], rel[3 + a][t - begin] = r[a];
  }
  for (int hand = 0; hand < 2; ++hand) {
    double var = 0;
    for (int a = 0; a < 3; ++a) {
      const auto& s = rel[3 * hand + a];
      const double m = mean_of(s);
      for (double x : s) var += (x - m) * (x - m) / static_cast<double>(n);
    }
    f[kPostureDims + 2 * hand] = std::sqrt(var);
    double speed = 0;  // this hand's mean speed
    for (int64_t t = 1; t < n; ++t) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += std::pow(rel[3 * hand + a][t] - rel[3 * hand + a][t - 1], 2);
      speed += std::sqrt(d2) * b.fps;
    }
    f[kPostureDims + 2 * hand + 1] = n > 1 ? speed / static_cast<double>(n - 1) : 0.0;
  }
  f[kPostureDims + kAmplitudeDims] = dominant_frequency(rel, b.fps);
  double zcr = 0;
  for (const auto& s : rel) {
    std::vector<double> v(s.size() > 1 ? s.size() - 1 : 0);
    for (size_t t = 0; t + 1 < s.size(); ++t) v[t] = s[t + 1] - s[t];
    zcr += v.size() > 1 ? sign_change_rate(v, b.fps) / 6.0 : 0.0;
  }
  f[kPostureDims + kAmplitudeDims + 1] = zcr;
  return f;
}

std::vector<std::vector<double>> track_segments(const BodyTrack& b, const SegmentOptions& o) {
  DG_CHECK(o.seconds > 0 && o.min_seconds > 0 && o.min_seconds <= o.seconds, "bad segment lengths ", o.seconds, " / ",
           o.min_seconds, " s");
  const int64_t len = std::max<int64_t>(2, std::llround(o.seconds * b.fps));
  const int64_t min_len = std::max<int64_t>(2, std::llround(o.min_seconds * b.fps));
  DG_CHECK(b.frames >= 2, "a motion of ", b.frames, " frame(s) cannot be classified");
  std::vector<std::vector<double>> out;
  for (int64_t s = 0; s < b.frames; s += len) {
    const int64_t e = std::min(b.frames, s + len);
    if (e - s >= min_len) out.push_back(segment_features(b, s, e));
  }
  if (out.empty()) out.push_back(segment_features(b, 0, b.frames));
  return out;
}

std::vector<double> mean_features(const std::vector<std::vector<double>>& segments) {
  DG_CHECK(!segments.empty(), "no segments to average");
  std::vector<double> m(segments[0].size(), 0.0);
  for (const auto& s : segments)
    for (size_t i = 0; i < m.size(); ++i) m[i] += s[i] / static_cast<double>(segments.size());
  return m;
}

void NearestCentroid::fit(const std::vector<std::vector<double>>& x, const std::vector<int>& labels, int classes) {
  DG_CHECK(!x.empty() && x.size() == labels.size(), "classifier: ", x.size(), " feature vectors for ", labels.size(),
           " labels");
  DG_CHECK(classes >= 1, "classifier: no classes");
  const size_t d = x[0].size();
  for (const auto& v : x) DG_CHECK(v.size() == d, "classifier: feature vectors of different lengths");
  mean_.assign(d, 0.0);
  scale_.assign(d, 1.0);
  const double n = static_cast<double>(x.size());
  for (const auto& v : x)
    for (size_t i = 0; i < d; ++i) mean_[i] += v[i] / n;
  std::vector<double> var(d, 0.0);
  for (const auto& v : x)
    for (size_t i = 0; i < d; ++i) var[i] += (v[i] - mean_[i]) * (v[i] - mean_[i]) / n;
  // Group weights only apply to vectors of the segment layout; other widths (tests) weigh 1.
  for (size_t i = 0; i < d; ++i) {
    double w = 1;
    if (d == static_cast<size_t>(kDims))
      for (FeatureGroup g : {FeatureGroup::Posture, FeatureGroup::Amplitude, FeatureGroup::Tempo}) {
        const GroupRange r = feature_group_range(g);
        if (static_cast<int>(i) >= r.begin && static_cast<int>(i) < r.end) w = 1 / std::sqrt(double(r.end - r.begin));
      }
    // A value that never varies in training carries no information: weight 0.
    scale_[i] = var[i] > 1e-18 ? w / std::sqrt(var[i]) : 0.0;
  }
  centroids_.assign(static_cast<size_t>(classes), std::vector<double>(d, 0.0));
  present_.assign(static_cast<size_t>(classes), false);
  std::vector<double> count(static_cast<size_t>(classes), 0.0);
  for (size_t k = 0; k < x.size(); ++k) {
    DG_CHECK(labels[k] >= 0 && labels[k] < classes, "classifier: label ", labels[k], " outside [0, ", classes, ")");
    const std::vector<double> s = scaled(x[k]);
    for (size_t i = 0; i < d; ++i) centroids_[labels[k]][i] += s[i];
    count[labels[k]] += 1;
  }
  for (int c = 0; c < classes; ++c) {
    present_[c] = count[c] > 0;
    if (present_[c])
      for (double& v : centroids_[c]) v /= count[c];
  }
}

std::vector<double> NearestCentroid::scaled(const std::vector<double>& x) const {
  DG_CHECK(x.size() == mean_.size(), "classifier: a ", x.size(), "-d vector for a ", mean_.size(), "-d classifier");
  std::vector<double> s(x.size());
  for (size_t i = 0; i < x.size(); ++i) s[i] = (x[i] - mean_[i]) * scale_[i];
  return s;
}

int NearestCentroid::predict(const std::vector<double>& x, FeatureGroup group) const {
  const std::vector<double> s = scaled(x);
  GroupRange r{0, static_cast<int>(s.size())};
  if (group != FeatureGroup::All) {
    DG_CHECK(s.size() == static_cast<size_t>(kDims), "classifier: feature groups need the segment layout");
    r = feature_group_range(group);
  }
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int c = 0; c < classes(); ++c) {
    if (!present_[c]) continue;
    double d = 0;
    for (int i = r.begin; i < r.end; ++i) d += (s[i] - centroids_[c][i]) * (s[i] - centroids_[c][i]);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

DG_NAMESPACE_END
