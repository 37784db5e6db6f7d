// Helpers shared by the motion tests: fixture paths and block-wise tolerances of the fixture
// README (1e-5 on unit vectors and quaternions, 1e-4 on centimetres, 5e-4 on velocities).
#pragma once
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "data/csv_matrix.hpp"
#include "data/motion_features.hpp"

namespace motion_test {

inline std::string fixture(const std::string& rel) { return std::string(DG_FIXTURES_DIR) + "/" + rel; }

// True (and a WARN) when the fixtures folder is absent, so that the caller can return.
inline bool fixtures_missing() {
  if (std::filesystem::exists(DG_FIXTURES_DIR)) return false;
  WARN("fixtures not found at " << DG_FIXTURES_DIR << "; skipping");
  return true;
}

// The tolerance of feature column c.
inline double feature_tolerance(const dg::MotionLayout& L, int c) {
  if (c < L.root_rot) return 1e-4;                   // root_pos, cm
  if (c < L.root_vel) return 1e-5;                   // root_rot
  if (c < L.local_pos) return 5e-4;                  // root velocities
  if (c < L.rot6d()) return 1e-4;                    // local positions
  if (c < L.local_vel()) return 1e-5;                // 6-D rotations
  if (c < L.gaze()) return 5e-4;                     // local velocities
  return 1e-4;                                       // gaze, cm
}

struct Worst {
  double excess = 0;  // largest |a − b| / tolerance
  int64_t row = -1;
  int col = -1;
  double a = 0, b = 0;
};

// Compares features with a reference matrix column by column at the README tolerances.
inline Worst compare_features(const dg::MotionFeatures& f, const dg::CsvMatrix& ref, double scale = 1.0) {
  REQUIRE(f.frames == ref.rows);
  REQUIRE(f.dim == ref.cols);
  const dg::MotionLayout L{static_cast<int>((f.dim - 16) / 15)};
  Worst w;
  for (int64_t t = 0; t < f.frames; ++t)
    for (int c = 0; c < f.dim; ++c) {
      const double a = f.at(t, c), b = ref.at(t, c);
      const double e = std::abs(a - b) / (feature_tolerance(L, c) * scale);
      if (!(e <= w.excess)) w = {e, t, c, a, b};
    }
  return w;
}

}  // namespace motion_test
