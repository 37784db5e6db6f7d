#include "data/motion_features.hpp"

#include <algorithm>
#include <cmath>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

MotionLayout MotionLayout::for_dim(int64_t dim) {
  DG_CHECK(dim > 16 && (dim - 16) % 15 == 0, "a motion feature of width ", dim,
           " fits no skeleton (the width is 16 + 15·joints; ZeroEGGS: 1141)");
  return MotionLayout{static_cast<int>((dim - 16) / 15)};
}

Tensor features_to_tensor(const MotionFeatures& f, std::string name) {
  DG_CHECK(f.values.size() == static_cast<size_t>(f.frames) * f.dim, "features_to_tensor: ", f.values.size(),
           " values for (", f.frames, ", ", f.dim, ")");
  Tensor t = Tensor::empty(Shape({f.frames, f.dim}), std::move(name));  // (frames, dim)
  for (size_t i = 0; i < f.values.size(); ++i) t[static_cast<int64_t>(i)] = static_cast<real>(f.values[i]);
  return t;
}

MotionFeatures features_from_tensor(const Tensor& t, double fps) {
  DG_CHECK(t.ndim() == 2, "features_from_tensor: expected (frames, features), got ", t.describe());
  DG_CHECK(fps > 0, "features_from_tensor: the frame rate must be positive, not ", fps);
  MotionFeatures f;
  f.frames = t.dim(0);
  f.dim = static_cast<int>(t.dim(1));
  f.fps = fps;
  f.dt = 1.0 / fps;
  f.values.resize(static_cast<size_t>(t.numel()));
  for (int64_t i = 0; i < t.numel(); ++i) f.values[i] = t[i];
  return f;
}

RatePlan plan_frame_rate(double source_frame_time, const MotionFeatureOptions& options, const std::string& source) {
  DG_CHECK(source_frame_time > 0 && std::isfinite(source_frame_time), source, ": the frame time must be positive, not ",
           source_frame_time);
  DG_CHECK(options.fps >= 0 && std::isfinite(options.fps), "the output frame rate must be >= 0, not ", options.fps);
  const double source_fps = 1.0 / source_frame_time;
  RatePlan plan;
  if (options.fps == 0 || std::abs(source_fps / options.fps - 1) < 1e-3) {
    plan.kind = RatePlan::Native;
    plan.dt = source_frame_time;  // as ZeroEGGS does: velocities use the file's frame time
    plan.fps = options.fps == 0 ? source_fps : options.fps;
    return plan;
  }
  const double ratio = source_fps / options.fps;
  plan.fps = options.fps;
  plan.dt = 1.0 / options.fps;
  if (ratio > 1 && std::abs(ratio - std::round(ratio)) < 1e-3 * ratio) {
    plan.kind = RatePlan::Decimate;
    plan.stride = static_cast<int>(std::round(ratio));
    return plan;
  }
  DG_CHECK(options.mismatch == RateMismatch::Resample, source, ": the source runs at ", source_fps,
           " fps, which is not a whole multiple of the requested ", options.fps,
           " fps (resampling was not allowed; extract at the native rate with fps = 0)");
  plan.kind = RatePlan::Resample;
  return plan;
}

namespace {

// The facing/look direction of a forward axis: its ground projection, normalised; `ok` is false
// when the axis points (almost) straight up or down.
Vec3 ground_direction(const Vec3& axis, bool& ok) {
  Vec3 f(axis.x(), 0.0, axis.z());
  const double n = f.norm();
  ok = n > 1e-9;
  return ok ? Vec3(f / n) : Vec3::UnitZ();
}

// Replaces the directions of frames where `ok` is false by the nearest earlier valid one (or
// the first valid one, or +Z when none is).
void fill_degenerate(std::vector<Vec3>& dir, const std::vector<char>& ok) {
  const int64_t n = static_cast<int64_t>(dir.size());
  int64_t first = -1;
  for (int64_t t = 0; t < n && first < 0; ++t)
    if (ok[t]) first = t;
  Vec3 last = first >= 0 ? dir[first] : Vec3::UnitZ();
  for (int64_t t = 0; t < n; ++t) {
    if (ok[t]) last = dir[t];
    else dir[t] = last;
  }
}

// The yaw quaternion from +Z to a unit ground direction f: normalise(1 + f_z, 0, f_x, 0); a half
// turn about Y when f = −Z exactly.
Quat yaw_from_facing(const Vec3& f) {
  const double w = 1.0 + f.z(), y = f.x();
  const double n = std::hypot(w, y);
  if (n < 1e-12) return {0, 0, 1, 0};
  return {w / n, 0, y / n, 0};
}

double median(std::vector<double> v) {
  const size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  if (n % 2 == 1) return v[h];
  const double upper = v[h];
  const double lower = *std::max_element(v.begin(), v.begin() + h);
  return 0.5 * (lower + upper);
}

// 2·log(pos(a ⊗ b⁻¹)) / dt: the angular velocity taking b to a.
Vec3 angular_velocity(const Quat& a, const Quat& b, double dt) {
  return 2.0 * quat_log(positive_w(a * conjugate(b))) / dt;
}

void put(double* dst, const Vec3& v) { dst[0] = v.x(), dst[1] = v.y(), dst[2] = v.z(); }
Vec3 get(const double* src) { return {src[0], src[1], src[2]}; }

}  // namespace

MotionFeatures motion_features_at_rate(const Motion& m, double dt, const MotionFeatureOptions& options) {
  const int J = m.joints();
  const int64_t T = m.frames;
  DG_CHECK(T >= 4, "motion features need at least 4 frames (for the velocities of frame 0); the motion has ", T);
  DG_CHECK(dt > 0, "motion features: the time step must be positive, not ", dt);
  const int ground = m.skeleton.require(options.ground_joint);
  const int head = m.skeleton.require(options.head_joint);
  const MotionLayout L{J};

  MotionFeatures f;
  f.frames = T;
  f.dim = L.dim();
  f.dt = dt;
  f.fps = 1.0 / dt;
  f.values.assign(static_cast<size_t>(T) * f.dim, 0.0);

  std::vector<Vec3> root_pos(T), facing(T), look(T);  // (T)
  std::vector<char> facing_ok(T), look_ok(T);
  std::vector<Quat> root_rot(T);                      // (T)
  std::vector<Quat> lrot(static_cast<size_t>(T) * J);  // (T, J) local rotations, hips root-relative

  // Pass 1: forward kinematics, the ground point and the facing and look directions.
  parallel_for(T, J * 80, [&](int64_t begin, int64_t end) {
    std::vector<Quat> grot(J);
    std::vector<Vec3> gpos(J);
    for (int64_t t = begin; t < end; ++t) {
      forward_kinematics(m, t, grot.data(), gpos.data());
      root_pos[t] = Vec3(gpos[ground].x(), 0.0, gpos[ground].z());
      bool ok;
      facing[t] = ground_direction(rotate(grot[0], Vec3::UnitZ()), ok);
      facing_ok[t] = ok;
      look[t] = ground_direction(rotate(grot[head], Vec3::UnitZ()), ok);
      look_ok[t] = ok;
    }
  });
  fill_degenerate(facing, facing_ok);
  fill_degenerate(look, look_ok);
  for (int64_t t = 0; t < T; ++t) root_rot[t] = yaw_from_facing(facing[t]);

  // The gaze target: the per-component median of where the head looks, gaze_distance away.
  Vec3 target;
  {
    std::vector<double> comp(T);
    for (int a = 0; a < 3; ++a) {
      for (int64_t t = 0; t < T; ++t) comp[t] = root_pos[t][a] + options.gaze_distance * look[t][a];
      target[a] = median(comp);
    }
  }

  // Pass 2: root pose, local positions and rotations (hips relative to the root), 6-D, gaze.
  parallel_for(T, J * 40, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      double* row = f.row(t);
      const Quat inv_root = conjugate(root_rot[t]);
      put(row + L.root_pos, root_pos[t]);
      row[L.root_rot + 0] = root_rot[t].w, row[L.root_rot + 1] = root_rot[t].x;
      row[L.root_rot + 2] = root_rot[t].y, row[L.root_rot + 3] = root_rot[t].z;
      for (int j = 0; j < J; ++j) {
        Quat q = m.rot(t, j);
        Vec3 p = m.pos(t, j);
        if (j == 0) {
          q = inv_root * q;
          p = rotate(inv_root, p - root_pos[t]);
        }
        lrot[t * J + j] = q;
        put(row + L.local_pos + 3 * j, p);
        const std::array<double, 6> six = quat_to_6d(q);
        std::copy(six.begin(), six.end(), row + L.rot6d() + 6 * j);
      }
      put(row + L.gaze(), rotate(inv_root, target - root_pos[t]));
    }
  });

  // Pass 3: velocities by backward differences; the root's in the previous frame's root space.
  auto root_vel_world = [&](int64_t t) { return Vec3((root_pos[t] - root_pos[t - 1]) / dt); };
  auto root_angvel_world = [&](int64_t t) { return angular_velocity(root_rot[t], root_rot[t - 1], dt); };
  parallel_for(T - 1, J * 60, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin + 1; t < end + 1; ++t) {
      double* row = f.row(t);
      const double* prev = f.row(t - 1);
      const Quat inv_prev_root = conjugate(root_rot[t - 1]);
      put(row + L.root_vel, rotate(inv_prev_root, root_vel_world(t)));
      put(row + L.root_angvel, rotate(inv_prev_root, root_angvel_world(t)));
      for (int j = 0; j < J; ++j) {
        const int c = L.local_pos + 3 * j;
        put(row + L.local_vel() + 3 * j, (get(row + c) - get(prev + c)) / dt);
        put(row + L.local_angvel() + 3 * j, angular_velocity(lrot[t * J + j], lrot[(t - 1) * J + j], dt));
      }
    }
  });
  // Frame 0: v[0] = v[1] − (v[3] − v[2]); the root's in world space, then into frame 0's root space.
  {
    const Quat inv_root0 = conjugate(root_rot[0]);
    put(f.row(0) + L.root_vel,
        rotate(inv_root0, root_vel_world(1) - (root_vel_world(3) - root_vel_world(2))));
    put(f.row(0) + L.root_angvel,
        rotate(inv_root0, root_angvel_world(1) - (root_angvel_world(3) - root_angvel_world(2))));
    for (int c = L.local_vel(); c < L.gaze(); ++c)
      f.row(0)[c] = f.row(1)[c] - (f.row(3)[c] - f.row(2)[c]);
  }
  return f;
}

namespace {
// motion_features_at_rate with the source named in its errors.
MotionFeatures features_of(const Motion& motion, const RatePlan& plan, const MotionFeatureOptions& options,
                           const std::string& source) {
  MotionFeatures f;
  try {
    f = motion_features_at_rate(motion, plan.dt, options);
  } catch (const Error& e) {
    DG_FAIL(source, ": ", e.what());
  }
  f.fps = plan.fps;
  return f;
}
}  // namespace

MotionFeatures extract_motion_features(const Motion& motion, const MotionFeatureOptions& options,
                                       const std::string& source) {
  const RatePlan plan = plan_frame_rate(motion.frame_time, options, source);
  switch (plan.kind) {
    case RatePlan::Native: return features_of(motion, plan, options, source);
    case RatePlan::Decimate: return features_of(decimate_motion(motion, plan.stride, plan.dt), plan, options, source);
    case RatePlan::Resample: return features_of(resample_motion(motion, plan.fps), plan, options, source);
  }
  return {};
}

MotionFeatures extract_motion_features(const Bvh& bvh, const MotionFeatureOptions& options) {
  const std::string source = bvh.source.empty() ? "BVH" : bvh.source;
  const RatePlan plan = plan_frame_rate(bvh.frame_time, options, source);
  if (plan.kind != RatePlan::Decimate) return extract_motion_features(motion_from_bvh(bvh), options, source);
  // Convert only the frames that are kept.
  return features_of(motion_from_bvh(bvh, plan.stride), plan, options, source);
}

MotionFeatures extract_motion_features(const Bvh& bvh, double out_fps) {
  MotionFeatureOptions options;
  options.fps = out_fps;
  return extract_motion_features(bvh, options);
}

DG_NAMESPACE_END
