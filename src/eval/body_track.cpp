#include "eval/body_track.hpp"

#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

double mean_second_difference(const std::vector<Vec3>& p, double fps) {
  if (p.size() < 3) return 0;
  double s = 0;
  for (size_t t = 1; t + 1 < p.size(); ++t) s += (p[t + 1] - 2 * p[t] + p[t - 1]).norm();
  return s / static_cast<double>(p.size() - 2) * fps * fps;
}

}  // namespace

const std::vector<std::string>& posture_joints() {
  static const std::vector<std::string> names = {
      "Spine",        "Spine1",      "Spine2",      "Spine3",   "Neck",         "Neck1",       "Head",
      "LeftShoulder", "LeftArm",     "LeftForeArm", "RightShoulder", "RightArm", "RightForeArm"};
  return names;
}

std::vector<double> BodyTrack::wrist_speed() const {
  std::vector<double> v(static_cast<size_t>(frames), 0.0);
  for (int64_t t = 1; t < frames; ++t) {
    const Vec3 dl = (left_wrist[t] - hips[t]) - (left_wrist[t - 1] - hips[t - 1]);
    const Vec3 dr = (right_wrist[t] - hips[t]) - (right_wrist[t - 1] - hips[t - 1]);
    v[t] = 0.5 * (dl.norm() + dr.norm()) * fps;
  }
  if (frames >= 2) v[0] = v[1];
  return v;
}

std::vector<double> BodyTrack::wrist_height() const {
  std::vector<double> h(static_cast<size_t>(frames), 0.0);
  for (int64_t t = 0; t < frames; ++t)
    h[t] = 0.5 * ((left_wrist[t].y() - hips[t].y()) + (right_wrist[t].y() - hips[t].y()));
  return h;
}

double BodyTrack::root_acceleration() const { return mean_second_difference(hips, fps); }

double BodyTrack::wrist_acceleration() const {
  return 0.5 * (mean_second_difference(left_wrist, fps) + mean_second_difference(right_wrist, fps));
}

BodyTrack body_track(const Motion& motion, double fps, const std::string& source) {
  DG_CHECK(fps > 0, "body_track: bad frame rate ", fps);
  DG_CHECK(motion.frames >= 1, source, ": the motion has no frames");
  const Skeleton& sk = motion.skeleton;
  auto joint = [&](const std::string& name) {
    const int j = sk.index_of(name);
    DG_CHECK(j >= 0, source, ": the skeleton has no joint '", name, "' (the metrics need the ZeroEGGS joint names)");
    return j;
  };
  const int hips = joint("Hips"), left = joint("LeftHand"), right = joint("RightHand");
  std::vector<int> posture;
  for (const std::string& n : posture_joints()) posture.push_back(joint(n));

  // At `fps`: decimate when the rate divides, else resample.
  const double src_fps = 1.0 / motion.frame_time;
  const double ratio = src_fps / fps;
  const int stride = static_cast<int>(std::lround(ratio));
  const Motion m = stride >= 1 && std::abs(ratio - stride) < 1e-3 * ratio
                       ? (stride == 1 ? motion : decimate_motion(motion, stride, motion.frame_time * stride))
                       : resample_motion(motion, fps);

  BodyTrack b;
  b.fps = fps;
  b.frames = m.frames;
  b.hips.resize(m.frames);
  b.left_wrist.resize(m.frames);
  b.right_wrist.resize(m.frames);
  const size_t P = posture.size();
  b.posture.resize(static_cast<size_t>(m.frames) * 6 * P);
  std::vector<Quat> grot(sk.joints());
  std::vector<Vec3> gpos(sk.joints());
  for (int64_t t = 0; t < m.frames; ++t) {
    forward_kinematics(m, t, grot.data(), gpos.data());
    b.hips[t] = gpos[hips];
    b.left_wrist[t] = gpos[left];
    b.right_wrist[t] = gpos[right];
    for (size_t i = 0; i < P; ++i) {
      const auto six = quat_to_6d(m.rot(t, posture[i]));
      for (int c = 0; c < 6; ++c) b.posture[(t * P + i) * 6 + c] = six[c];
    }
  }
  return b;
}

Motion motion_at_rate(const Bvh& bvh, double fps) {
  DG_CHECK(fps > 0, "motion_at_rate: bad frame rate ", fps);
  const double ratio = bvh.fps() / fps;
  const int stride = static_cast<int>(std::lround(ratio));
  if (stride >= 1 && std::abs(ratio - stride) < 1e-3 * ratio) return motion_from_bvh(bvh, stride);
  return resample_motion(motion_from_bvh(bvh), fps);
}

BodyTrack body_track(const Bvh& bvh, double fps) { return body_track(motion_at_rate(bvh, fps), fps, bvh.source); }

DG_NAMESPACE_END
