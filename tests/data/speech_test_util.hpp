// Helpers shared by the speech, text and dataset tests.
#pragma once
#include <sndfile.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "data/feature_matrix.hpp"

namespace dg_test {

inline std::string fixture(const std::string& rel) { return std::string(DG_FIXTURES_DIR) + "/" + rel; }

// True (and a WARN) when the shared fixtures are not there.
inline bool fixtures_missing(const std::string& rel) {
  if (std::filesystem::exists(fixture(rel))) return false;
  WARN("fixture " << fixture(rel) << " not found: skipping");
  return true;
}

// A fresh empty directory under the build tree.
inline std::filesystem::path scratch_dir(const std::string& name) {
  std::filesystem::path p = std::filesystem::path(DG_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

inline double max_abs_diff(const dg::FeatureMatrix& a, const dg::FeatureMatrix& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return (a - b).cwiseAbs().maxCoeff();
}

// Writes interleaved float frames with libsndfile in any format (for the reader tests).
inline void write_sound(const std::string& path, const std::vector<float>& interleaved, int channels, int rate,
                        int format) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  REQUIRE(f != nullptr);
  sf_writef_float(f, interleaved.data(), static_cast<sf_count_t>(interleaved.size() / channels));
  sf_close(f);
}

inline std::vector<float> sine(double hz, double seconds, int rate, double amplitude) {
  std::vector<float> x(static_cast<size_t>(seconds * rate));
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(amplitude * std::sin(2 * M_PI * hz * i / rate));
  return x;
}

}  // namespace dg_test
