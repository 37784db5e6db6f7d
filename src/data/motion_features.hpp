// The ZeroEGGS / DiffuseStyleGesture motion feature (SPEC §5): per frame, for J joints,
//   root_pos 3 | root_rot 4 | root_vel 3 | root_angvel 3 | local positions 3J | 6-D rotations 6J |
//   local velocities 3J | local angular velocities 3J | gaze direction 3
// = 16 + 15J values (1141 for the 75-joint ZeroEGGS skeleton), joint-major inside each block.
// Computed in double precision.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data/bvh.hpp"
#include "data/motion.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

constexpr int kZeggsJoints = 75;
constexpr int kZeggsMotionDim = 1141;

// Column offsets of each block for a skeleton of `joints` joints.
struct MotionLayout {
  int joints = kZeggsJoints;
  static constexpr int root_pos = 0, root_rot = 3, root_vel = 7, root_angvel = 10, local_pos = 13;
  int rot6d() const { return 13 + 3 * joints; }
  int local_vel() const { return 13 + 9 * joints; }
  int local_angvel() const { return 13 + 12 * joints; }
  int gaze() const { return 13 + 15 * joints; }
  int dim() const { return 16 + 15 * joints; }
  // The number of joints for a feature width, or a dg::Error if no skeleton gives it.
  static MotionLayout for_dim(int64_t dim);
};

struct MotionFeatures {
  int64_t frames = 0;
  int dim = 0;
  double fps = 0;  // the nominal frame rate of the rows
  double dt = 0;   // the time step the velocities were divided by (ZeroEGGS: the file's frame time
                   // at the native rate, 1/fps after decimation)
  std::vector<double> values;  // (frames, dim), row-major

  double* row(int64_t t) { return values.data() + t * dim; }
  const double* row(int64_t t) const { return values.data() + t * dim; }
  double at(int64_t t, int c) const { return values[t * dim + c]; }
};

// Conversions for the model side: a (frames, dim) Tensor of `real` (float32 in `deepgesture`),
// e.g. a dataset entry or a sampled motion, and back (dt = 1/fps).
Tensor features_to_tensor(const MotionFeatures& features, std::string name = "motion");
MotionFeatures features_from_tensor(const Tensor& t, double fps);

// What to do when the output rate does not divide the source rate.
enum class RateMismatch {
  Resample,  // interpolate the motion to the output rate (slerp rotations, linear positions) [ours]
  Reject,    // a dg::Error naming both rates
};

struct MotionFeatureOptions {
  double fps = 20;  // output frame rate; 0 = the source's own rate
  RateMismatch mismatch = RateMismatch::Resample;
  std::string ground_joint = "Spine2";  // root_pos = this joint's world position with y = 0
  std::string head_joint = "Head";      // gaze comes from this joint's forward axis
  double gaze_distance = 100;           // cm: the assumed listener distance
};

// How a source is brought to the output rate. Source rates count as equal when they agree to
// 0.1 % (ZeroEGGS writes 0.016667 for 1/60 s).
struct RatePlan {
  enum Kind { Native, Decimate, Resample } kind = Native;
  int stride = 1;       // Decimate: keep every stride-th frame (no filtering, as ZeroEGGS does)
  double dt = 0;        // the time step of the output rows
  double fps = 0;       // the nominal output rate
};
RatePlan plan_frame_rate(double source_frame_time, const MotionFeatureOptions& options, const std::string& source);

// Features of a BVH file (the hips must be joint 0; ground and head joints by name).
MotionFeatures extract_motion_features(const Bvh& bvh, const MotionFeatureOptions& options = {});
MotionFeatures extract_motion_features(const Bvh& bvh, double out_fps);
// Features of a motion already at the output rate; velocities are divided by `dt`.
MotionFeatures motion_features_at_rate(const Motion& motion, double dt, const MotionFeatureOptions& options = {});
// Brings `motion` to options.fps (see plan_frame_rate) and extracts the features.
MotionFeatures extract_motion_features(const Motion& motion, const MotionFeatureOptions& options = {},
                                       const std::string& source = "motion");

DG_NAMESPACE_END
