// Conformance of the 1141-d motion feature with the reference pipeline (fixtures/golden).
#include <catch2/catch.hpp>

#include "data/bvh.hpp"
#include "data/motion_features.hpp"
#include "data/norm_stats.hpp"
#include "motion_fixtures.hpp"

using namespace dg;
using motion_test::fixture;

#define REPORT_WORST(w) \
  INFO("worst at row " << (w).row << " col " << (w).col << ": ours " << (w).a << " ref " << (w).b << " (" << (w).excess << "× tolerance)")

TEST_CASE("motion features at 20 fps match the reference (3-channel input)") {
  if (motion_test::fixtures_missing()) return;
  const Bvh bvh = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  const MotionFeatures f = extract_motion_features(bvh, 20.0);
  CHECK(f.dim == kZeggsMotionDim);
  CHECK(f.dt == Approx(0.05).epsilon(1e-12));
  const motion_test::Worst w = motion_test::compare_features(f, read_csv_matrix(fixture("golden/expected_features_20fps.csv")));
  REPORT_WORST(w);
  CHECK(w.excess <= 1.0);
}

TEST_CASE("motion features at 60 fps match the reference and use the file's frame time") {
  if (motion_test::fixtures_missing()) return;
  const Bvh bvh = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  const MotionFeatures f = extract_motion_features(bvh, 60.0);
  CHECK(f.dt == 0.016667);
  const motion_test::Worst w = motion_test::compare_features(f, read_csv_matrix(fixture("golden/expected_features_60fps.csv")));
  REPORT_WORST(w);
  CHECK(w.excess <= 1.0);
}

TEST_CASE("6-channel and 3-channel BVH inputs give identical features") {
  if (motion_test::fixtures_missing()) return;
  const MotionFeatures a = extract_motion_features(read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh")), 20.0);
  const MotionFeatures b = extract_motion_features(read_bvh(fixture("golden/synthetic_zeggs_60fps_6ch.bvh")), 20.0);
  REQUIRE(a.values.size() == b.values.size());
  double worst = 0;
  for (size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  CHECK(worst <= 1e-9);
}

TEST_CASE("normalised 20 fps features match the reference with the DSG statistics") {
  if (motion_test::fixtures_missing()) return;
  MotionFeatures f = extract_motion_features(read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh")), 20.0);
  const NormStats stats = load_norm_stats(fixture("stats"));
  REQUIRE(stats.dim() == kZeggsMotionDim);
  stats.normalize(f.values);
  // A normalised value's tolerance is the raw tolerance divided by max(std, 0.01).
  const CsvMatrix ref = read_csv_matrix(fixture("golden/expected_features_20fps_normalized.csv"));
  REQUIRE(ref.rows == f.frames);
  const MotionLayout L;
  double worst = 0;
  for (int64_t t = 0; t < f.frames; ++t)
    for (int c = 0; c < f.dim; ++c) {
      const double tol = motion_test::feature_tolerance(L, c) / std::max(stats.std[c], 0.01);
      worst = std::max(worst, std::abs(f.at(t, c) - ref.at(t, c)) / tol);
    }
  CHECK(worst <= 1.0);
}
