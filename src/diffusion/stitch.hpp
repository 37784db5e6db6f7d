// Generating a whole file clip by clip (SPEC §4): which conditioning frames each clip sees,
// which seed it gets, and how consecutive clips are joined.
//
// Clips have M = 88 frames and advance M − N = 80; clip i covers output frames
// [80i − 8, 80i + 80) in the time of the speech, so its first N = 8 frames overlap the previous
// clip's last 8 (clip 0's first 8 belong to a zero-speech prefix and are dropped at the end).
#pragma once
#include <cstdint>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

enum class Crossfade {
  Linear,  // [ours] blend the N overlapping frames with w_old = (N − j)/(N + 1)
  Dsg      // the released DSG loop: only overlap frame 0, at 0.5
};

struct ClipLayout {
  int64_t n_poses = 88;  // M
  int64_t n_seed = 8;    // N
  int64_t stride() const { return n_poses - n_seed; }
  // Clips needed to cover `frames` output frames (at least one).
  int64_t clips_for(int64_t frames) const;
  // The conditioning rows of clip i: frames [stride·i − N, stride·i − N + M) of `per_frame`
  // (frames, C), zeros where that range is outside [0, frames). -> (M, C)
  Tensor clip_condition(const Tensor& per_frame, int64_t clip) const;
};

// Joins clips (each (M, D), normalised features) into one sequence.
class ClipStitcher {
 public:
  ClipStitcher(ClipLayout layout, Crossfade mode, int64_t root_dims = 3);
  // The seed for the next clip: the last N frames of the previous clip's raw output, or zeros
  // (the data mean in normalised space) before the first clip. -> (N, D)
  Tensor next_seed(int64_t feature_dim) const;
  // Appends a clip's raw model output (M, D).
  void push(const Tensor& clip);
  // The joined frames with the first N dropped and the length cut to `frames`. -> (frames, D)
  Tensor finish(int64_t frames) const;

 private:
  ClipLayout layout_;
  Crossfade mode_;
  int64_t root_dims_;
  Tensor previous_raw_;          // (M, D) last pushed clip as the model produced it
  std::vector<real> joined_;     // row-major (rows, D)
  int64_t rows_ = 0, dim_ = 0;
};

DG_NAMESPACE_END
