// Features → BVH (SPEC §6) against the reference outputs, and the round trip.
#include <catch2/catch.hpp>

#include "data/bvh.hpp"
#include "data/motion_features.hpp"
#include "data/motion_inverse.hpp"
#include "data/savgol.hpp"
#include "motion_fixtures.hpp"

using namespace dg;
using motion_test::fixture;

namespace {

MotionFeatures features_from_csv(const std::string& path, double fps) {
  const CsvMatrix m = read_csv_matrix(path);
  MotionFeatures f;
  f.frames = m.rows;
  f.dim = static_cast<int>(m.cols);
  f.fps = fps;
  f.dt = 1.0 / fps;
  f.values = m.values;
  return f;
}

struct BvhDiff {
  double offset = 0, root_pos = 0, rotation = 0;  // max abs: cm, cm, rotation-matrix element
};

// Compares two BVHs with the same hierarchy numerically: offsets, the root's position channels
// and every joint's rotation (as matrices, so that equivalent Euler triples compare equal).
BvhDiff compare_bvh(const Bvh& a, const Bvh& b) {
  REQUIRE(a.joints.size() == b.joints.size());
  REQUIRE(a.frames == b.frames);
  BvhDiff d;
  const Motion ma = motion_from_bvh(a), mb = motion_from_bvh(b);
  for (size_t j = 0; j < a.joints.size(); ++j) {
    CHECK(a.joints[j].name == b.joints[j].name);
    d.offset = std::max(d.offset, (a.joints[j].offset - b.joints[j].offset).cwiseAbs().maxCoeff());
  }
  for (int64_t t = 0; t < a.frames; ++t) {
    d.root_pos = std::max(d.root_pos, (ma.pos(t, 0) - mb.pos(t, 0)).cwiseAbs().maxCoeff());
    for (int j = 0; j < ma.joints(); ++j)
      d.rotation = std::max(d.rotation, (quat_to_matrix(ma.rot(t, j)) - quat_to_matrix(mb.rot(t, j))).cwiseAbs().maxCoeff());
  }
  return d;
}

// Decodes the reference's features (and, as a second check, our own features of the same clip)
// and compares with the reference's BVH.
void check_against(const std::string& expected, bool smooth) {
  const Bvh src = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  const Skeleton skel = src.skeleton();
  for (const MotionFeatures& f : {features_from_csv(fixture("golden/expected_features_20fps.csv"), 20),
                                  extract_motion_features(src, 20.0)}) {
    const Bvh ours = features_to_bvh(f, skel, InverseOptions::reference(smooth));
    const Bvh ref = read_bvh(fixture(expected));
    CHECK(ours.frames == 3 * f.frames);
    CHECK(format_bvh(ours).find("Frame Time: 0.016667\n") != std::string::npos);
    const BvhDiff d = compare_bvh(ours, ref);
    INFO("max differences: offsets " << d.offset << " cm, root " << d.root_pos << " cm, rotations " << d.rotation);
    CHECK(d.offset <= 1e-4);
    CHECK(d.root_pos <= 1e-4);
    CHECK(d.rotation <= 1e-5);
  }
}

}  // namespace

TEST_CASE("features to BVH without smoothing matches the reference (expected_inverse_nosmooth.bvh)") {
  if (motion_test::fixtures_missing()) return;
  check_against("golden/expected_inverse_nosmooth.bvh", false);
}

TEST_CASE("features to BVH with Savitzky-Golay (15, 2) matches the reference (expected_inverse_savgol15.bvh)") {
  if (motion_test::fixtures_missing()) return;
  check_against("golden/expected_inverse_savgol15.bvh", true);
}

TEST_CASE("features -> BVH -> features reproduces the features") {
  if (motion_test::fixtures_missing()) return;
  const Bvh src = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  const MotionFeatures f = extract_motion_features(src, 20.0);
  // Our defaults: the skeleton's offsets and a normalised root rotation.
  const Bvh bvh = parse_bvh(format_bvh(features_to_bvh(f, src.skeleton())), "round trip");
  const MotionFeatures g = extract_motion_features(bvh, 20.0);
  REQUIRE(g.frames == f.frames);
  const motion_test::Worst w = motion_test::compare_features(g, read_csv_matrix(fixture("golden/expected_features_20fps.csv")));
  INFO("worst at row " << w.row << " col " << w.col << ": " << w.a << " vs " << w.b);
  CHECK(w.excess <= 1.0);
}
