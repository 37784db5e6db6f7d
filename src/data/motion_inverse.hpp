// Features → motion → BVH (SPEC §6): only root_pos, root_rot, the local positions and the 6-D
// rotations are used; velocities are not integrated.
#pragma once
#include "data/bvh.hpp"
#include "data/motion.hpp"
#include "data/motion_features.hpp"
#include "data/skeleton.hpp"

DG_NAMESPACE_BEGIN

enum class Upsample {
  Repeat,  // each feature frame repeated `factor` times (the reference)
  Linear,  // positions linear, rotations normalised-linear [ours]
  Slerp,   // positions linear, rotations slerp [ours]
};
Upsample parse_upsample(const std::string& name);  // "repeat" | "linear" | "slerp"

struct InverseOptions {
  bool smooth = false;  // Savitzky–Golay over every feature channel before decoding
  int savgol_window = 15;
  int savgol_order = 2;
  int upsample_factor = 3;  // output frames per feature frame (20 → 60 fps)
  Upsample upsample = Upsample::Repeat;
  // [ours] Normalise root_rot before applying it. The reference applies the raw (after smoothing,
  // non-unit) quaternion with ZeroEGGS' formulas, which scales the hips offset slightly.
  bool normalize_root_rot = true;
  // The OFFSETs written: the skeleton's (ours) or, as DSG does, frame 0 of the decoded local
  // positions (the hips' OFFSET is then its frame-0 world position).
  enum class Offsets { Skeleton, FirstFrame } offsets = Offsets::Skeleton;
  // The options that reproduce DSG's pose2bvh exactly.
  static InverseOptions reference(bool smooth) {
    InverseOptions o;
    o.smooth = smooth;
    o.normalize_root_rot = false;
    o.offsets = Offsets::FirstFrame;
    return o;
  }
};

// Decodes (frames, 16 + 15J) features on `skeleton` (which supplies names, parents and, with
// Offsets::Skeleton, the offsets) into a motion at features.fps · upsample_factor. Only the hips
// take their translation from the features; the other joints use the offsets.
Motion features_to_motion(const MotionFeatures& features, const Skeleton& skeleton, const InverseOptions& options = {});
// features_to_motion, then the ZeroEGGS BVH layout (Euler ZYX, root with 6 channels).
Bvh features_to_bvh(const MotionFeatures& features, const Skeleton& skeleton, const InverseOptions& options = {});

DG_NAMESPACE_END
