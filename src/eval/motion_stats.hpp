// Motion statistics users ask for, computed from a BVH's joint world positions:
//  - mean speed and acceleration per joint group (root, spine, head, arms, hands);
//  - velocity histograms per group, compared with a Hellinger distance;
//  - beat consistency: how close motion beats (minima of the upper-body speed) come to speech
//    onsets (the BEAT / GENEA form: the mean over onsets of exp(−d²/(2σ²)), σ = 0.1 s, d = the
//    time to the nearest motion beat);
//  - diversity: the mean distance between motions of the same speech.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "data/bvh.hpp"

DG_NAMESPACE_BEGIN

enum class JointGroup { Root, Spine, Head, Arms, Hands };
constexpr int kJointGroups = 5;
const char* joint_group_name(JointGroup g);  // "root" | "spine" | "head" | "arms" | "hands"
// The group of a joint by its (ZeroEGGS-style) name, or -1 for joints in none (legs, ends).
// Root: the first joint; spine: Spine*; head: Neck*, Head*; arms: *Shoulder, *Arm, *ForeArm;
// hands: *Hand and the fingers (*Hand<Finger><k>); names ending in "End" belong to none.
int joint_group_of(const std::string& name, bool is_root);

// World positions of every joint per frame at the BVH's own rate.
struct JointPositions {
  double fps = 0;
  int64_t frames = 0;
  int joints = 0;
  std::vector<std::string> names;
  std::vector<int> group;        // (joints) joint_group_of, -1 = none
  std::vector<Vec3> positions;   // (frames, joints) cm
  const Vec3& at(int64_t t, int j) const { return positions[t * joints + j]; }
};
JointPositions joint_positions(const Bvh& bvh);

struct GroupStats {
  std::array<double, kJointGroups> speed{};         // cm/s, mean over the group's joints and frames
  std::array<double, kJointGroups> acceleration{};  // cm/s², |second difference|·fps²
  // Speed histograms per group: kSpeedBins bins of kSpeedBinWidth cm/s, the last collecting
  // everything faster. Counts (joint-frames).
  static constexpr int kSpeedBins = 50;
  static constexpr double kSpeedBinWidth = 5.0;  // 0–250 cm/s
  std::array<std::vector<double>, kJointGroups> histogram;
  int64_t frames = 0;
  void add(const GroupStats& other);  // pools histograms; speed/acceleration weighted by frames
};
GroupStats group_stats(const JointPositions& p);

// Hellinger distance between two histograms (normalised to sum 1): √(1 − Σ√(p·q)), in [0, 1].
// An empty histogram is a dg::Error.
double hellinger(const std::vector<double>& p, const std::vector<double>& q);

// Speech onsets (seconds): the positive rise of the log RMS energy in 10 ms hops, smoothed over
// 30 ms, peaks above its mean + 1 std, at least 100 ms apart.
std::vector<double> speech_onsets(const std::vector<float>& samples, int rate);
// Motion beats (seconds): local minima of the mean speed of the spine, head, arms and hands
// joints (smoothed over 5 frames at 60 fps, i.e. 1/12 s), where the speed dips below its
// neighbours within ±0.1 s.
std::vector<double> motion_beats(const JointPositions& p);
// The mean over onsets of exp(−d²/(2σ²)); NaN when there are no onsets or no beats.
double beat_consistency(const std::vector<double>& onsets, const std::vector<double>& beats, double sigma = 0.1);

// The mean distance (cm) between the same joint in two motions, over joints and the common
// frames: how different two samples of the same speech are. Different skeletons are an error.
double mean_pose_distance(const JointPositions& a, const JointPositions& b);

DG_NAMESPACE_END
