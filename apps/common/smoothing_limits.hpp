// The output smoothing's Savitzky–Golay window, as every place that takes one checks it: the
// configuration's sample section, the checkpoint's sample_* attributes and dg-sample's flags.
#pragma once
#include <cstdint>

namespace dg {

// Frames of the widest window (10 s at 20 fps): wider only flattens the gestures away.
inline constexpr int64_t kMaxSmoothWindow = 201;

// A window the smoother takes: an odd number of frames in [3, kMaxSmoothWindow]. (Where a
// setting may turn smoothing off, 0 means off and is checked by the caller.)
inline bool valid_smooth_window(int64_t frames) {
  return frames >= 3 && frames <= kMaxSmoothWindow && frames % 2 == 1;
}

// A polynomial order that fits the window: below its frame count.
inline bool valid_smooth_order(int64_t order, int64_t window) { return order >= 0 && order < window; }

}  // namespace dg
