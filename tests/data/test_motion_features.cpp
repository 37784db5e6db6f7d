// Motion features beyond the golden files: frame rates, the real ZeroEGGS take, degenerate
// poses, the skeleton, upsampling.
#include <catch2/catch.hpp>

#include <cmath>

#include "data/bvh.hpp"
#include "data/motion_features.hpp"
#include "data/motion_inverse.hpp"
#include "motion_fixtures.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

using namespace dg;
using motion_test::fixture;

namespace {
bool all_finite(const MotionFeatures& f) {
  for (double v : f.values)
    if (!std::isfinite(v)) return false;
  return true;
}
}  // namespace

TEST_CASE("the real 30 fps ZeroEGGS take goes through the extractor at its own rate without NaN") {
  if (motion_test::fixtures_missing()) return;
  const Bvh bvh = read_bvh(fixture("zeggs_take/067_Speech_2_x_1_0.bvh"));
  REQUIRE(bvh.frames == 2065);
  CHECK(bvh.fps() == Approx(30.0));
  MotionFeatureOptions native;
  native.fps = 0;  // the file's own rate
  const MotionFeatures f = extract_motion_features(bvh, native);
  CHECK(f.frames == 2065);
  CHECK(f.dim == kZeggsMotionDim);
  CHECK(f.fps == Approx(30.0));
  CHECK(f.dt == Approx(1.0 / 30));
  CHECK(all_finite(f));
  // Root rotations are unit yaw quaternions; 6-D columns are unit vectors.
  const MotionLayout L;
  for (int64_t t = 0; t < f.frames; t += 97) {
    const double* r = f.row(t);
    CHECK(std::sqrt(r[3] * r[3] + r[4] * r[4] + r[5] * r[5] + r[6] * r[6]) == Approx(1.0).margin(1e-12));
    CHECK(r[4] == 0.0);
    CHECK(r[6] == 0.0);
    CHECK(r[1] == 0.0);  // root_pos has y = 0
    CHECK(std::hypot(r[L.rot6d()], r[L.rot6d() + 1], r[L.rot6d() + 2]) == Approx(1.0).margin(1e-12));
  }
  // Asking for 30 fps explicitly gives the same; 20 fps from 30 fps is resampled, not mislabelled.
  CHECK(extract_motion_features(bvh, 30.0).values == f.values);
  const MotionFeatures g = extract_motion_features(bvh, 20.0);
  CHECK(g.fps == 20.0);
  CHECK(g.dt == 0.05);
  CHECK(g.frames == 1377);  // ⌊68.8 s · 20⌋ + 1
  CHECK(all_finite(g));
  MotionFeatureOptions strict;
  strict.fps = 20;
  strict.mismatch = RateMismatch::Reject;
  CHECK_THROWS_WITH(extract_motion_features(bvh, strict), Catch::Contains("067_Speech_2_x_1_0.bvh") && Catch::Contains("30"));
}

TEST_CASE("frame-rate plans: native, decimation by a whole factor, resampling or rejection") {
  MotionFeatureOptions o;
  o.fps = 20;
  RatePlan p = plan_frame_rate(0.016667, o, "a");
  CHECK(p.kind == RatePlan::Decimate);
  CHECK(p.stride == 3);
  CHECK(p.dt == 0.05);
  p = plan_frame_rate(1.0 / 120, o, "a");
  CHECK(p.kind == RatePlan::Decimate);
  CHECK(p.stride == 6);
  p = plan_frame_rate(0.05, o, "a");
  CHECK(p.kind == RatePlan::Native);
  CHECK(p.dt == 0.05);
  p = plan_frame_rate(1.0 / 50, o, "a");
  CHECK(p.kind == RatePlan::Resample);  // 50 / 20 = 2.5
  p = plan_frame_rate(1.0 / 10, o, "a");
  CHECK(p.kind == RatePlan::Resample);  // upsampling
  o.mismatch = RateMismatch::Reject;
  CHECK_THROWS_WITH(plan_frame_rate(1.0 / 50, o, "take.bvh"), Catch::Contains("take.bvh") && Catch::Contains("50"));
  o.fps = 0;
  p = plan_frame_rate(1.0 / 50, o, "a");
  CHECK(p.kind == RatePlan::Native);
  CHECK(p.fps == Approx(50));
}

TEST_CASE("resampling a 60 fps motion to 20 fps by interpolation equals decimation") {
  if (motion_test::fixtures_missing()) return;
  const Motion m = motion_from_bvh(read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh")));
  Motion exact = m;
  exact.frame_time = 1.0 / 60;  // so that 20 fps samples fall on source frames
  const Motion r = resample_motion(exact, 20);
  const Motion d = decimate_motion(exact, 3, 0.05);
  REQUIRE(r.frames == d.frames);
  for (int64_t t = 0; t < r.frames; ++t)
    for (int j = 0; j < r.joints(); ++j) {
      CHECK(std::abs(std::abs(dot(r.rot(t, j), d.rot(t, j))) - 1) < 1e-12);
      CHECK((r.pos(t, j) - d.pos(t, j)).norm() < 1e-9);
    }
}

TEST_CASE("a degenerate facing (hips pointing straight up) gives finite features") {
  if (motion_test::fixtures_missing()) return;
  Motion m = motion_from_bvh(read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh")));
  // Tip the hips so that their forward axis points straight up in frames 10..20; with the spine,
  // neck and head straight, the head then looks straight up too: no facing and no look direction.
  for (int64_t t = 0; t < m.frames; ++t)
    for (int j = 1; j <= m.skeleton.require("Head"); ++j) m.rot(t, j) = Quat::identity();
  for (int64_t t = 10; t <= 20; ++t) m.rot(t, 0) = axis_quat(Axis::X, -M_PI / 2);
  MotionFeatureOptions native;
  native.fps = 0;
  const MotionFeatures f = extract_motion_features(m, native);
  CHECK(all_finite(f));
  // The facing of the degenerate frames is carried over from frame 9.
  for (int64_t t = 10; t <= 20; ++t)
    for (int c = 3; c < 7; ++c) CHECK(f.at(t, c) == f.at(9, c));
  // Every frame degenerate: facing +Z.
  for (int64_t t = 0; t < m.frames; ++t) m.rot(t, 0) = axis_quat(Axis::X, -M_PI / 2);
  const MotionFeatures g = extract_motion_features(m, native);
  CHECK(all_finite(g));
  CHECK(g.at(50, 3) == 1.0);
  // Too short a motion is a clear error.
  m.resize(3);
  CHECK_THROWS_WITH(extract_motion_features(m, native), Catch::Contains("at least 4 frames"));
}

TEST_CASE("the built-in ZeroEGGS hierarchy equals the fixture skeletons") {
  if (motion_test::fixtures_missing()) return;
  const Skeleton z = zeggs_skeleton();
  for (const char* file : {"golden/synthetic_zeggs_60fps.bvh", "skeleton/Geno_bind.bvh", "zeggs_take/067_Speech_2_x_1_0.bvh"}) {
    const Skeleton s = read_bvh(fixture(file)).skeleton();
    CHECK(s.names == z.names);
    CHECK(s.parents == z.parents);
  }
}

TEST_CASE("slerp and linear upsampling decode to the feature frames at multiples of the factor") {
  if (motion_test::fixtures_missing()) return;
  const Bvh src = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  const MotionFeatures f = extract_motion_features(src, 20.0);
  InverseOptions repeat;
  const Motion a = features_to_motion(f, src.skeleton(), repeat);
  for (Upsample mode : {Upsample::Slerp, Upsample::Linear}) {
    InverseOptions o;
    o.upsample = mode;
    const Motion b = features_to_motion(f, src.skeleton(), o);
    REQUIRE(b.frames == 3 * f.frames);
    CHECK(b.frame_time == Approx(1.0 / 60));
    for (int64_t t = 0; t < b.frames; ++t)
      for (int j = 0; j < b.joints(); ++j) {
        if (t % 3 == 0) {
          CHECK(std::abs(std::abs(dot(a.rot(t, j), b.rot(t, j))) - 1) < 1e-12);
        } else {
          // In between: on the arc between the neighbouring feature frames.
          const int64_t i0 = t / 3 * 3, i1 = std::min<int64_t>(i0 + 3, b.frames - 3);
          const double a0 = std::abs(dot(b.rot(t, j), a.rot(i0, j))), a1 = std::abs(dot(b.rot(t, j), a.rot(i1, j)));
          CHECK(a0 >= std::abs(dot(a.rot(i0, j), a.rot(i1, j))) - 1e-12);
          CHECK(a1 >= std::abs(dot(a.rot(i0, j), a.rot(i1, j))) - 1e-12);
        }
      }
    // The hips translate linearly in between.
    const Vec3 mid = b.pos(4, 0), want = a.pos(3, 0) + (a.pos(6, 0) - a.pos(3, 0)) / 3.0;
    CHECK((mid - want).norm() < 1e-9);
  }
  CHECK(parse_upsample("slerp") == Upsample::Slerp);
  CHECK_THROWS_AS(parse_upsample("cubic"), Error);
}

TEST_CASE("features to BVH: normalising the root rotation matters only for non-unit quaternions") {
  if (motion_test::fixtures_missing()) return;
  const Bvh src = read_bvh(fixture("golden/synthetic_zeggs_60fps.bvh"));
  MotionFeatures f = extract_motion_features(src, 20.0);
  InverseOptions ours, raw;
  raw.normalize_root_rot = false;
  const Motion a = features_to_motion(f, src.skeleton(), ours), b = features_to_motion(f, src.skeleton(), raw);
  CHECK((a.pos(30, 0) - b.pos(30, 0)).norm() < 1e-9);
  // Scale root_rot by 1.1 (as a network might output): ours is unaffected.
  for (int64_t t = 0; t < f.frames; ++t)
    for (int c = 3; c < 7; ++c) f.row(t)[c] *= 1.1;
  const Motion c = features_to_motion(f, src.skeleton(), ours), d = features_to_motion(f, src.skeleton(), raw);
  CHECK((a.pos(30, 0) - c.pos(30, 0)).norm() < 1e-9);
  CHECK((a.pos(30, 0) - d.pos(30, 0)).norm() > 1e-3);
  // Wrong widths and skeletons are errors.
  f.dim = 1140;
  CHECK_THROWS_AS(features_to_motion(f, src.skeleton(), ours), Error);
}

TEST_CASE("the real take: features -> BVH -> features at 30 fps on its own skeleton") {
  if (motion_test::fixtures_missing()) return;
  const Bvh src = read_bvh(fixture("zeggs_take/067_Speech_2_x_1_0.bvh"));
  MotionFeatureOptions native;
  native.fps = 0;
  const MotionFeatures f = extract_motion_features(src, native);
  InverseOptions o;
  o.upsample_factor = 1;
  const Bvh back = parse_bvh(format_bvh(features_to_bvh(f, src.skeleton(), o)), "take round trip");
  const MotionFeatures g = extract_motion_features(back, native);
  REQUIRE(g.frames == f.frames);
  // The written frame time has 6 decimals (0.033333), so velocities agree relatively, the rest
  // at the README tolerances; Euler angles written to 1e-6° limit the 6-D agreement to ~1e-7.
  const MotionLayout L;
  double worst = 0;
  int worst_col = -1;
  for (int64_t t = 0; t < f.frames; ++t)
    for (int c = 0; c < f.dim; ++c) {
      const bool velocity = (c >= L.root_vel && c < L.local_pos) || (c >= L.local_vel() && c < L.gaze());
      const double tol = velocity ? 5e-4 + 2e-5 * std::abs(f.at(t, c)) : motion_test::feature_tolerance(L, c);
      const double e = std::abs(f.at(t, c) - g.at(t, c)) / tol;
      if (e > worst) worst = e, worst_col = c;
    }
  INFO("worst column " << worst_col);
  CHECK(worst <= 1.0);
}

TEST_CASE("BVH parsing and feature extraction give identical results at 1 and 2 threads") {
  if (motion_test::fixtures_missing()) return;
  const int before = num_threads();
  set_num_threads(1);
  const Bvh a = read_bvh(fixture("zeggs_take/067_Speech_2_x_1_0.bvh"));
  const MotionFeatures fa = extract_motion_features(a, 20.0);
  set_num_threads(2);
  const Bvh b = read_bvh(fixture("zeggs_take/067_Speech_2_x_1_0.bvh"));
  const MotionFeatures fb = extract_motion_features(b, 20.0);
  set_num_threads(before);
  CHECK(a.motion == b.motion);
  CHECK(fa.values == fb.values);
}

TEST_CASE("motion features convert to and from (frames, dim) tensors") {
  MotionFeatures f;
  f.frames = 2;
  f.dim = kZeggsMotionDim;
  f.fps = 20;
  f.dt = 0.05;
  for (int i = 0; i < 2 * kZeggsMotionDim; ++i) f.values.push_back(0.25 * i);
  const Tensor t = features_to_tensor(f);
  CHECK(t.shape() == Shape({2, kZeggsMotionDim}));
  CHECK(t[1141] == 0.25f * 1141);
  const MotionFeatures g = features_from_tensor(t, 20);
  CHECK(g.values == f.values);  // quarter steps are exact in float32
  CHECK(g.dt == 0.05);
  CHECK_THROWS_AS(features_from_tensor(Tensor::zeros(Shape({3})), 20), Error);
}
