// A motion as local joint transforms per frame: the form the feature code, the ZeroEGGS
// preparation steps (stretching, centring) and the BVH writer work on.
#pragma once
#include <cstdint>
#include <vector>

#include "data/bvh.hpp"
#include "data/rotation.hpp"
#include "data/skeleton.hpp"

DG_NAMESPACE_BEGIN

struct Motion {
  Skeleton skeleton;
  double frame_time = 0;        // seconds
  int64_t frames = 0;
  std::vector<Quat> rotations;  // (frames, joints) local rotations, unit quaternions
  std::vector<Vec3> positions;  // (frames, joints) local translations, cm

  int joints() const { return skeleton.joints(); }
  Quat& rot(int64_t t, int j) { return rotations[t * joints() + j]; }
  const Quat& rot(int64_t t, int j) const { return rotations[t * joints() + j]; }
  Vec3& pos(int64_t t, int j) { return positions[t * joints() + j]; }
  const Vec3& pos(int64_t t, int j) const { return positions[t * joints() + j]; }
  void resize(int64_t n_frames);  // keeps the skeleton and frame time
};

// Local transforms from BVH channels: a joint's translation is its OFFSET with each position
// channel replacing that axis (as ZeroEGGS' loader does); its rotation is the product of its
// rotation channels in file order (degrees; "Z Y X" gives q_z ⊗ q_y ⊗ q_x). With stride > 1 only
// every stride-th frame is converted (decimation without filtering) and the frame time is
// multiplied by the stride.
Motion motion_from_bvh(const Bvh& bvh, int stride = 1);

// The ZeroEGGS layout of SPEC §6: the root with Xposition Yposition Zposition then the rotation
// channels in `order`, every other joint with the rotation channels only, an End Site (offset 0)
// under each leaf, OFFSETs from the skeleton.
Bvh motion_to_bvh(const Motion& motion, EulerOrder order = EulerOrder::parse("zyx"));

// The motion at a new frame rate: frame k is the source at time k/fps (up to the last source
// frame), positions interpolated linearly and rotations by slerp.
Motion resample_motion(const Motion& motion, double fps);

// Frames [0, frames) with a stride (for decimation without filtering: 60 → 20 fps keeps every 3rd).
Motion decimate_motion(const Motion& motion, int stride, double new_frame_time);

// World (global) transforms by forward kinematics of frame t: G_rot[j] = G_rot[p]·L_rot[j],
// G_pos[j] = G_rot[p]·L_pos[j] + G_pos[p]. Output arrays have one entry per joint.
void forward_kinematics(const Motion& motion, int64_t t, Quat* grot, Vec3* gpos);

DG_NAMESPACE_END
