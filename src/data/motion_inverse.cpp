#include "data/motion_inverse.hpp"

#include <cmath>

#include "data/savgol.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

// A name -> enum parser like train's parse_data_loading: each names its own choices in its error.
Upsample parse_upsample(const std::string& name) {
  if (name == "repeat") return Upsample::Repeat;
  if (name == "linear") return Upsample::Linear;
  if (name == "slerp") return Upsample::Slerp;
  DG_FAIL("unknown upsampling '", name, "' (expected repeat, linear or slerp)");
}

namespace {
Vec3 get(const double* p) { return {p[0], p[1], p[2]}; }
}  // namespace

Motion features_to_motion(const MotionFeatures& features, const Skeleton& skeleton, const InverseOptions& options) {
  skeleton.validate();
  const MotionLayout L = MotionLayout::for_dim(features.dim);
  const int J = L.joints;
  DG_CHECK(skeleton.joints() == J, "features of width ", features.dim, " describe ", J, " joints; the skeleton has ",
           skeleton.joints());
  const int64_t T = features.frames;
  DG_CHECK(T >= 1, "features_to_motion: no frames");
  DG_CHECK(features.values.size() == static_cast<size_t>(T) * features.dim, "features_to_motion: ",
           features.values.size(), " values for (", T, ", ", features.dim, ")");
  DG_CHECK(options.upsample_factor >= 1, "features_to_motion: upsample factor ", options.upsample_factor);
  for (double v : features.values) DG_CHECK(std::isfinite(v), "features_to_motion: the features contain NaN or inf");

  std::vector<double> values = features.values;  // (T, D)
  if (options.smooth) savgol_filter_columns(values, T, features.dim, options.savgol_window, options.savgol_order);

  // Decode at the feature rate: hips in world space, the other joints' rotations from 6-D.
  std::vector<Quat> rot(static_cast<size_t>(T) * J);  // (T, J)
  std::vector<Vec3> pos(static_cast<size_t>(T) * J);  // (T, J)
  parallel_for(T, J * 120, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const double* row = values.data() + t * features.dim;
      Quat root_rot{row[L.root_rot], row[L.root_rot + 1], row[L.root_rot + 2], row[L.root_rot + 3]};
      if (options.normalize_root_rot) {
        const double n = norm(root_rot);
        root_rot = n > 0 ? Quat{root_rot.w / n, root_rot.x / n, root_rot.y / n, root_rot.z / n} : Quat::identity();
      }
      for (int j = 0; j < J; ++j) {
        Quat q = matrix_to_quat(matrix_from_6d(row + L.rot6d() + 6 * j));
        Vec3 p = get(row + L.local_pos + 3 * j);
        if (j == 0) {
          p = rotate(root_rot, p) + get(row + L.root_pos);
          q = root_rot * q;
        }
        rot[t * J + j] = q;
        pos[t * J + j] = p;
      }
    }
  });

  Motion m;
  m.skeleton = skeleton;
  if (options.offsets == InverseOptions::Offsets::FirstFrame)
    for (int j = 0; j < J; ++j) m.skeleton.offsets[j] = pos[j];
  const double fps = features.fps > 0 ? features.fps : 1.0 / features.dt;
  m.frame_time = 1.0 / (fps * options.upsample_factor);
  const int k = options.upsample_factor;
  m.resize(T * k);
  parallel_for(T * k, J * 40, [&](int64_t begin, int64_t end) {
    for (int64_t o = begin; o < end; ++o) {
      int64_t i0 = o / k, i1 = i0;
      double a = 0;
      if (options.upsample != Upsample::Repeat && i0 + 1 < T) i1 = i0 + 1, a = static_cast<double>(o % k) / k;
      for (int j = 0; j < J; ++j) {
        const Quat& q0 = rot[i0 * J + j];
        const Quat& q1 = rot[i1 * J + j];
        Quat q = q0;
        if (a > 0) q = options.upsample == Upsample::Slerp ? slerp(q0, q1, a) : nlerp(q0, q1, a);
        if (a > 0 && j == 0 && !options.normalize_root_rot) {
          // Keep the reference's (non-unit) length on the hips when interpolating.
          const double n = (1 - a) * norm(q0) + a * norm(q1);
          q = {q.w * n, q.x * n, q.y * n, q.z * n};
        }
        m.rot(o, j) = q;
        m.pos(o, j) = j == 0 ? Vec3((1 - a) * pos[i0 * J] + a * pos[i1 * J]) : m.skeleton.offsets[j];
      }
    }
  });
  return m;
}

Bvh features_to_bvh(const MotionFeatures& features, const Skeleton& skeleton, const InverseOptions& options) {
  return motion_to_bvh(features_to_motion(features, skeleton, options));
}

DG_NAMESPACE_END
