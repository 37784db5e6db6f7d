// What the metrics read from a motion: the world positions of the hips and both wrists per frame
// at a chosen rate, and the local rotations of the posture joints. Computed from a BVH (forward
// kinematics), so generated and recorded motion are measured by the same code.
//
// Joint names are ZeroEGGS': Hips (the root), LeftHand / RightHand (the wrists) and the posture
// joints Spine, Spine1, Spine2, Spine3, Neck, Neck1, Head, {Left,Right}{Shoulder,Arm,ForeArm}.
#pragma once
#include <string>
#include <vector>

#include "data/bvh.hpp"
#include "data/motion.hpp"

DG_NAMESPACE_BEGIN

// The posture joints, in the order their rotations appear in BodyTrack::posture.
const std::vector<std::string>& posture_joints();

struct BodyTrack {
  double fps = 0;
  int64_t frames = 0;
  std::vector<Vec3> hips, left_wrist, right_wrist;  // (frames) world positions, cm
  std::vector<double> posture;                      // (frames, 6·posture joints) local 6-D rotations

  // (frames) the speed of each wrist relative to the hips, |Δp|·fps in cm/s, averaged over the
  // two hands; frame 0 repeats frame 1 so the series keeps the motion's length.
  std::vector<double> wrist_speed() const;
  // (frames) the height of the wrists above the hips (world Y, cm), averaged over the two hands:
  // how far the hands are raised into the gesture space.
  std::vector<double> wrist_height() const;
  // Mean per-frame acceleration |p[t+1] − 2p[t] + p[t−1]|·fps² (cm/s²) of the hips, and of the
  // two wrists (world positions, averaged over the hands). 0 for fewer than 3 frames.
  double root_acceleration() const;
  double wrist_acceleration() const;
};

// The motion at `fps`: decimated without filtering when the BVH rate is a whole multiple of it
// (60 -> 20 fps keeps every 3rd frame), resampled otherwise. A skeleton without the joints
// above is a dg::Error naming the file and joint.
BodyTrack body_track(const Bvh& bvh, double fps);
// The motion of a BVH at `fps`, brought there the same way (decimation or resampling).
Motion motion_at_rate(const Bvh& bvh, double fps);
BodyTrack body_track(const Motion& motion, double fps, const std::string& source);

DG_NAMESPACE_END
