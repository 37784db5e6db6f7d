#include "render/figure.hpp"

#include "data/motion.hpp"
#include "render/names.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Left and forward from one pose: the mean of the left points minus the mean of the right points,
// made horizontal; without side names, the horizontal axis of largest spread (sign arbitrary).
void figure_axes(const Vec3* p, const std::vector<BodySide>& sides, const Vec3& up, Vec3& left, Vec3& forward) {
  const int n = static_cast<int>(sides.size());
  Vec3 sum_l = Vec3::Zero(), sum_r = Vec3::Zero(), mean = Vec3::Zero();
  int nl = 0, nr = 0;
  for (int i = 0; i < n; ++i) {
    mean += p[i];
    if (sides[i] == BodySide::Left) sum_l += p[i], ++nl;
    if (sides[i] == BodySide::Right) sum_r += p[i], ++nr;
  }
  mean /= n;
  Vec3 l = Vec3::Zero();
  if (nl > 0 && nr > 0) l = sum_l / nl - sum_r / nr;
  l -= l.dot(up) * up;
  if (l.norm() < 1e-6) {
    // 2x2 covariance of the horizontal offsets; its leading eigenvector is the widest direction.
    const Vec3 a = up.unitOrthogonal(), b = up.cross(a);
    double saa = 0, sab = 0, sbb = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 d = p[i] - mean;
      saa += d.dot(a) * d.dot(a), sab += d.dot(a) * d.dot(b), sbb += d.dot(b) * d.dot(b);
    }
    const double angle = 0.5 * std::atan2(2 * sab, saa - sbb);
    l = std::cos(angle) * a + std::sin(angle) * b;
  }
  left = l.normalized();
  forward = left.cross(up);
}

}  // namespace

BodySide side_from_name(const std::string& name) {
  const std::string s = lowercase(name);
  if (s.find("left") != std::string::npos) return BodySide::Left;
  if (s.find("right") != std::string::npos) return BodySide::Right;
  if (ends_with(s, "_l") || ends_with(s, ".l") || s.rfind("l_", 0) == 0) return BodySide::Left;
  if (ends_with(s, "_r") || ends_with(s, ".r") || s.rfind("r_", 0) == 0) return BodySide::Right;
  // CMU / Poser style: a lower-case l or r before an upper-case letter ("lShldr", "rThigh").
  if (name.size() >= 2 && std::isupper(static_cast<unsigned char>(name[1]))) {
    if (name[0] == 'l') return BodySide::Left;
    if (name[0] == 'r') return BodySide::Right;
  }
  return BodySide::Centre;
}

Figure figure_from_bvh(const Bvh& bvh, const std::string& label) {
  DG_CHECK(bvh.frames > 0, bvh.source, ": the motion has no frames");
  const Motion motion = motion_from_bvh(bvh);
  const int J = motion.joints();

  Figure f;
  f.label = label;
  f.fps = 1.0 / motion.frame_time;
  f.frames = motion.frames;
  // Joints first (so point j is joint j), then the End Sites.
  std::vector<int> end_of;  // (End Sites) the joint each one hangs from
  for (int j = 0; j < J; ++j) {
    f.names.push_back(bvh.joints[j].name);
    f.parents.push_back(bvh.joints[j].parent);
  }
  for (int j = 0; j < J; ++j)
    if (bvh.joints[j].end_site) {
      f.names.push_back(bvh.joints[j].name + "/end");
      f.parents.push_back(j);
      end_of.push_back(j);
    }
  const int P = f.num_points();
  for (int i = 0; i < P; ++i) {
    const BodySide own = i < J ? side_from_name(f.names[i]) : BodySide::Centre;
    f.sides.push_back(own == BodySide::Centre && f.parents[i] >= 0 ? f.sides[f.parents[i]] : own);
  }
  for (int j = 0; j < J && f.head < 0; ++j)
    if (lowercase(f.names[j]) == "head") f.head = j;
  for (int j = 0; j < J && f.head < 0; ++j)
    if (lowercase(f.names[j]).find("head") != std::string::npos) f.head = j;
  for (int i = 0; i < P && f.head >= 0 && f.head_top < 0; ++i)
    if (f.parents[i] == f.head) f.head_top = i;

  // The rest pose (every rotation the identity) says which way the skeleton faces when unrotated.
  Motion rest;
  rest.skeleton = motion.skeleton;
  rest.frame_time = motion.frame_time;
  rest.resize(1);
  for (int j = 0; j < J; ++j) rest.rot(0, j) = Quat::identity(), rest.pos(0, j) = motion.skeleton.offsets[j];
  std::vector<Quat> grot(J);    // (J) world rotations of one frame
  std::vector<Vec3> gpos(J);    // (J) world positions of one frame
  std::vector<Vec3> pose(P);    // (P) joints + End Sites of one frame
  auto pose_of = [&](const Motion& m, int64_t t) {
    forward_kinematics(m, t, grot.data(), gpos.data());
    for (int j = 0; j < J; ++j) pose[j] = gpos[j];
    for (size_t e = 0; e < end_of.size(); ++e) {
      const int j = end_of[e];
      pose[J + e] = gpos[j] + rotate(grot[j], *bvh.joints[j].end_site);
    }
  };
  pose_of(rest, 0);
  Vec3 rest_left, rest_forward;
  figure_axes(pose.data(), f.sides, f.up, rest_left, rest_forward);

  f.points.resize(static_cast<size_t>(f.frames) * P);
  f.facing.resize(f.frames);
  for (int64_t t = 0; t < f.frames; ++t) {
    pose_of(motion, t);
    std::copy(pose.begin(), pose.end(), f.points.begin() + t * P);
    // The head's rest orientation is the identity in its own frame, so its facing is the rest
    // forward rotated by the head's world rotation (the root's, without a head).
    f.facing[t] = rotate(grot[f.head >= 0 ? f.head : 0], rest_forward);
  }
  figure_axes(f.frame(0), f.sides, f.up, f.left, f.forward);
  return f;
}

DG_NAMESPACE_END
