#include "data/motion.hpp"

#include <cmath>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

void Motion::resize(int64_t n_frames) {
  frames = n_frames;
  rotations.assign(static_cast<size_t>(n_frames) * joints(), Quat::identity());
  positions.assign(static_cast<size_t>(n_frames) * joints(), Vec3::Zero());
}

Motion motion_from_bvh(const Bvh& bvh, int stride) {
  DG_CHECK(stride >= 1, "motion_from_bvh: stride ", stride);
  Motion m;
  m.skeleton = bvh.skeleton();
  m.skeleton.validate();
  m.frame_time = bvh.frame_time * stride;
  m.resize((bvh.frames + stride - 1) / stride);
  const int J = m.joints();
  constexpr double kDeg = M_PI / 180.0;
  parallel_for(m.frames, J * 40, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const double* row = bvh.row(t * stride);
      for (int j = 0; j < J; ++j) {
        const BvhJoint& joint = bvh.joints[j];
        Vec3 p = joint.offset;
        Quat q = Quat::identity();
        for (size_t c = 0; c < joint.channels.size(); ++c) {
          const BvhChannel ch = joint.channels[c];
          const double v = row[joint.first_channel + c];
          if (is_rotation(ch))
            q = q * axis_quat(static_cast<Axis>(channel_axis(ch)), v * kDeg);
          else
            p[channel_axis(ch)] = v;
        }
        m.rot(t, j) = q;
        m.pos(t, j) = p;
      }
    }
  });
  return m;
}

Bvh motion_to_bvh(const Motion& m, EulerOrder order) {
  m.skeleton.validate();
  DG_CHECK(m.frame_time > 0, "motion_to_bvh: the frame time must be positive, not ", m.frame_time);
  const int J = m.joints();
  DG_CHECK(m.rotations.size() == static_cast<size_t>(m.frames) * J && m.positions.size() == m.rotations.size(),
           "motion_to_bvh: ", m.rotations.size(), " rotations and ", m.positions.size(), " positions for ", m.frames,
           " frames of ", J, " joints");
  Bvh bvh;
  std::vector<bool> leaf(J, true);
  for (int j = 1; j < J; ++j) leaf[m.skeleton.parents[j]] = false;
  for (int j = 0; j < J; ++j) {
    BvhJoint bj;
    bj.name = m.skeleton.names[j];
    bj.parent = m.skeleton.parents[j];
    bj.offset = m.skeleton.offsets[j];
    if (j == 0) bj.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    for (Axis a : order.axes) bj.channels.push_back(static_cast<BvhChannel>(3 + static_cast<int>(a)));
    if (leaf[j]) bj.end_site = Vec3::Zero();
    bvh.joints.push_back(std::move(bj));
  }
  bvh.index_channels();
  bvh.frame_time = m.frame_time;
  bvh.frames = m.frames;
  bvh.motion.assign(static_cast<size_t>(m.frames) * bvh.channels, 0.0);
  constexpr double kRad = 180.0 / M_PI;
  parallel_for(m.frames, J * 60, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      double* row = bvh.row(t);
      const Vec3 root = m.pos(t, 0);
      *row++ = root.x(), *row++ = root.y(), *row++ = root.z();
      for (int j = 0; j < J; ++j) {
        const Vec3 e = quat_to_euler(m.rot(t, j), order) * kRad;
        *row++ = e[0], *row++ = e[1], *row++ = e[2];
      }
    }
  });
  return bvh;
}

Motion resample_motion(const Motion& src, double fps) {
  DG_CHECK(fps > 0 && std::isfinite(fps), "resample_motion: the frame rate must be positive, not ", fps);
  DG_CHECK(src.frames >= 1, "resample_motion: the motion has no frames");
  const double duration = (src.frames - 1) * src.frame_time;
  // Frames at k/fps for every k with k/fps <= duration (a tiny tolerance keeps the last frame
  // when the durations agree up to rounding).
  const int64_t n = static_cast<int64_t>(std::floor(duration * fps + 1e-6)) + 1;
  Motion out;
  out.skeleton = src.skeleton;
  out.frame_time = 1.0 / fps;
  out.resize(n);
  const int J = src.joints();
  parallel_for(n, J * 60, [&](int64_t begin, int64_t end) {
    for (int64_t k = begin; k < end; ++k) {
      const double u = std::min(k / fps / src.frame_time, static_cast<double>(src.frames - 1));
      const int64_t i0 = std::min(static_cast<int64_t>(std::floor(u)), src.frames - 1);
      const int64_t i1 = std::min(i0 + 1, src.frames - 1);
      const double a = u - i0;
      for (int j = 0; j < J; ++j) {
        out.pos(k, j) = (1 - a) * src.pos(i0, j) + a * src.pos(i1, j);
        out.rot(k, j) = a == 0 ? src.rot(i0, j) : slerp(src.rot(i0, j), src.rot(i1, j), a);
      }
    }
  });
  return out;
}

Motion decimate_motion(const Motion& src, int stride, double new_frame_time) {
  DG_CHECK(stride >= 1, "decimate_motion: stride ", stride);
  Motion out;
  out.skeleton = src.skeleton;
  out.frame_time = new_frame_time;
  out.resize((src.frames + stride - 1) / stride);
  const int J = src.joints();
  for (int64_t k = 0; k < out.frames; ++k)
    for (int j = 0; j < J; ++j) {
      out.rot(k, j) = src.rot(k * stride, j);
      out.pos(k, j) = src.pos(k * stride, j);
    }
  return out;
}

void forward_kinematics(const Motion& m, int64_t t, Quat* grot, Vec3* gpos) {
  const int J = m.joints();
  grot[0] = m.rot(t, 0);
  gpos[0] = m.pos(t, 0);
  for (int j = 1; j < J; ++j) {
    const int p = m.skeleton.parents[j];
    gpos[j] = rotate(grot[p], m.pos(t, j)) + gpos[p];
    grot[j] = grot[p] * m.rot(t, j);
  }
}

DG_NAMESPACE_END
