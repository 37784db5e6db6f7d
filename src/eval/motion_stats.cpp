#include "eval/motion_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "data/motion.hpp"
#include "eval/signal.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// (frames) mean speed of the joints in `use` (cm/s); frame 0 repeats frame 1.
std::vector<double> mean_joint_speed(const JointPositions& p, const std::vector<bool>& use) {
  std::vector<double> v(static_cast<size_t>(p.frames), 0.0);
  int n = 0;
  for (bool u : use) n += u;
  if (n == 0 || p.frames < 2) return v;
  for (int64_t t = 1; t < p.frames; ++t) {
    double s = 0;
    for (int j = 0; j < p.joints; ++j)
      if (use[j]) s += (p.at(t, j) - p.at(t - 1, j)).norm();
    v[t] = s / n * p.fps;
  }
  v[0] = v[1];
  return v;
}

}  // namespace

const char* joint_group_name(JointGroup g) {
  static const char* names[] = {"root", "spine", "head", "arms", "hands"};
  return names[static_cast<int>(g)];
}

int joint_group_of(const std::string& name, bool is_root) {
  if (is_root) return static_cast<int>(JointGroup::Root);
  if (ends_with(name, "End")) return -1;
  if (contains(name, "Hand")) return static_cast<int>(JointGroup::Hands);
  if (contains(name, "Spine")) return static_cast<int>(JointGroup::Spine);
  if (contains(name, "Neck") || contains(name, "Head")) return static_cast<int>(JointGroup::Head);
  if (contains(name, "Shoulder") || contains(name, "Arm")) return static_cast<int>(JointGroup::Arms);
  return -1;
}

JointPositions joint_positions(const Bvh& bvh) {
  const Motion m = motion_from_bvh(bvh);
  JointPositions p;
  p.fps = bvh.fps();
  p.frames = m.frames;
  p.joints = m.joints();
  p.names = m.skeleton.names;
  for (int j = 0; j < p.joints; ++j) p.group.push_back(joint_group_of(p.names[j], m.skeleton.parents[j] < 0));
  p.positions.resize(static_cast<size_t>(p.frames) * p.joints);
  std::vector<Quat> grot(p.joints);
  for (int64_t t = 0; t < p.frames; ++t) forward_kinematics(m, t, grot.data(), p.positions.data() + t * p.joints);
  return p;
}

void GroupStats::add(const GroupStats& o) {
  const double total = static_cast<double>(frames + o.frames);
  for (int g = 0; g < kJointGroups; ++g) {
    if (total > 0) {
      speed[g] = (speed[g] * frames + o.speed[g] * o.frames) / total;
      acceleration[g] = (acceleration[g] * frames + o.acceleration[g] * o.frames) / total;
    }
    if (histogram[g].empty()) histogram[g].assign(kSpeedBins, 0.0);
    for (size_t b = 0; b < o.histogram[g].size(); ++b) histogram[g][b] += o.histogram[g][b];
  }
  frames += o.frames;
}

GroupStats group_stats(const JointPositions& p) {
  GroupStats s;
  s.frames = p.frames;
  for (auto& h : s.histogram) h.assign(GroupStats::kSpeedBins, 0.0);
  std::array<double, kJointGroups> speed_n{}, acc_n{};
  for (int j = 0; j < p.joints; ++j) {
    const int g = p.group[j];
    if (g < 0) continue;
    for (int64_t t = 1; t < p.frames; ++t) {
      const double v = (p.at(t, j) - p.at(t - 1, j)).norm() * p.fps;
      s.speed[g] += v, speed_n[g] += 1;
      const int bin = std::min(GroupStats::kSpeedBins - 1, static_cast<int>(v / GroupStats::kSpeedBinWidth));
      s.histogram[g][bin] += 1;
      if (t + 1 < p.frames) {
        s.acceleration[g] += (p.at(t + 1, j) - 2 * p.at(t, j) + p.at(t - 1, j)).norm() * p.fps * p.fps;
        acc_n[g] += 1;
      }
    }
  }
  for (int g = 0; g < kJointGroups; ++g) {
    s.speed[g] = speed_n[g] > 0 ? s.speed[g] / speed_n[g] : 0.0;
    s.acceleration[g] = acc_n[g] > 0 ? s.acceleration[g] / acc_n[g] : 0.0;
  }
  return s;
}

double hellinger(const std::vector<double>& p, const std::vector<double>& q) {
  DG_CHECK(p.size() == q.size(), "hellinger: histograms of ", p.size(), " and ", q.size(), " bins");
  double sp = 0, sq = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    DG_CHECK(p[i] >= 0 && q[i] >= 0, "hellinger: negative counts");
    sp += p[i], sq += q[i];
  }
  DG_CHECK(sp > 0 && sq > 0, "hellinger: an empty histogram");
  double bc = 0;
  for (size_t i = 0; i < p.size(); ++i) bc += std::sqrt(p[i] / sp * q[i] / sq);
  return std::sqrt(std::max(0.0, 1 - bc));
}

std::vector<double> speech_onsets(const std::vector<float>& samples, int rate) {
  DG_CHECK(rate > 0, "speech_onsets: bad rate ", rate);
  const int hop = std::max(1, rate / 100), win = 2 * hop;  // 10 ms hops, 20 ms windows
  const int64_t n = static_cast<int64_t>(samples.size());
  const int64_t frames = n >= win ? (n - win) / hop + 1 : 0;
  if (frames < 3) return {};
  std::vector<double> rms(static_cast<size_t>(frames)), loge(static_cast<size_t>(frames));
  double peak = 0;
  for (int64_t k = 0; k < frames; ++k) {
    double s = 0;
    for (int64_t i = k * hop; i < k * hop + win; ++i) s += double(samples[i]) * samples[i];
    rms[k] = std::sqrt(s / win);
    peak = std::max(peak, rms[k]);
  }
  if (peak <= 0) return {};
  for (int64_t k = 0; k < frames; ++k) loge[k] = std::log(std::max(rms[k], 1e-3 * peak));  // floor at −60 dB
  std::vector<double> rise(static_cast<size_t>(frames), 0.0);
  for (int64_t k = 1; k < frames; ++k) rise[k] = std::max(0.0, loge[k] - loge[k - 1]);
  rise = centred_moving_average(rise, 3);
  const double m = mean_of(rise);
  double var = 0;
  for (double r : rise) var += (r - m) * (r - m);
  const double threshold = m + std::sqrt(var / static_cast<double>(frames));
  std::vector<double> onsets;
  double last_value = 0;
  for (int64_t k = 1; k + 1 < frames; ++k) {
    if (!(rise[k] > threshold && rise[k] > rise[k - 1] && rise[k] >= rise[k + 1])) continue;
    // Onsets of sound, not of noise in silence: the next 30 ms must reach −30 dB of the peak.
    const int64_t ahead = std::min(frames - 1, k + 3);
    if (rms[ahead] < 0.03 * peak && rms[k] < 0.03 * peak) continue;
    const double t = (k * hop + 0.5 * win) / static_cast<double>(rate);
    if (!onsets.empty() && t - onsets.back() < 0.1) {
      if (rise[k] > last_value) onsets.back() = t, last_value = rise[k];
      continue;
    }
    onsets.push_back(t);
    last_value = rise[k];
  }
  return onsets;
}

std::vector<double> motion_beats(const JointPositions& p) {
  std::vector<bool> upper(static_cast<size_t>(p.joints));
  for (int j = 0; j < p.joints; ++j) upper[j] = p.group[j] > static_cast<int>(JointGroup::Root);
  const std::vector<double> v = centred_moving_average(mean_joint_speed(p, upper), 5);
  const int64_t half = std::max<int64_t>(1, std::llround(0.1 * p.fps));
  std::vector<double> beats;
  for (int64_t t = 1; t + 1 < p.frames; ++t) {
    bool minimum = v[t] < v[t - 1] || v[t] < v[t + 1];
    for (int64_t u = std::max<int64_t>(0, t - half); minimum && u <= std::min(p.frames - 1, t + half); ++u)
      if (v[u] < v[t] || (v[u] == v[t] && u < t)) minimum = false;
    if (minimum) beats.push_back(t / p.fps);
  }
  return beats;
}

double beat_consistency(const std::vector<double>& onsets, const std::vector<double>& beats, double sigma) {
  if (onsets.empty() || beats.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double o : onsets) {
    double d = std::numeric_limits<double>::infinity();
    for (double b : beats) d = std::min(d, std::abs(o - b));
    s += std::exp(-d * d / (2 * sigma * sigma));
  }
  return s / static_cast<double>(onsets.size());
}

double mean_pose_distance(const JointPositions& a, const JointPositions& b) {
  DG_CHECK(a.names == b.names, "mean_pose_distance: the motions have different skeletons");
  const int64_t n = std::min(a.frames, b.frames);
  DG_CHECK(n >= 1, "mean_pose_distance: an empty motion");
  double s = 0;
  for (int64_t t = 0; t < n; ++t)
    for (int j = 0; j < a.joints; ++j) s += (a.at(t, j) - b.at(t, j)).norm();
  return s / static_cast<double>(n * a.joints);
}

DG_NAMESPACE_END
