// Precomputed (WavLM-style) features from .npy and HDF5, and their interpolation.
#include "data/precomputed_features.hpp"

#include <catch2/catch.hpp>

#include "speech_test_util.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

using namespace dg;

TEST_CASE("precomputed features: align_corners interpolation is torch's (219 -> 88)", "[audio]") {
  FeatureMatrix src(219, 2);  // a linear ramp and a parabola
  for (int i = 0; i < 219; ++i) src(i, 0) = 3.0 * i + 1, src(i, 1) = double(i) * i;
  FeatureMatrix out = interpolate_align_corners(src, 88);
  REQUIRE(out.rows() == 88);
  CHECK(out(0, 0) == 1.0);
  CHECK(out(87, 0) == Approx(3.0 * 218 + 1));
  CHECK(out(87, 1) == Approx(218.0 * 218));
  for (int i = 0; i < 88; ++i) {
    const double pos = i * 218.0 / 87.0;
    REQUIRE(out(i, 0) == Approx(3.0 * pos + 1));
    const int lo = int(pos);
    const double a = pos - lo;
    REQUIRE(out(i, 1) == Approx((1 - a) * lo * lo + a * (lo + 1.0) * (lo + 1.0)));
  }
  CHECK(interpolate_align_corners(src, 1)(0, 0) == 1.0);
}

TEST_CASE("precomputed features: .npy float32/float64 and HDF5 are read and bad shapes name the file", "[audio]") {
  const auto dir = dg_test::scratch_dir("precomputed");
  std::vector<double> v(50 * 4);
  for (size_t i = 0; i < v.size(); ++i) v[i] = 0.25 * i;
  write_npy((dir / "a32.npy").string(), {50, 4}, v, false);
  write_npy((dir / "a64.npy").string(), {50, 4}, v, true);
  for (const char* name : {"a32.npy", "a64.npy"}) {
    FeatureMatrix m = read_precomputed_features((dir / name).string());
    REQUIRE(m.rows() == 50);
    REQUIRE(m.cols() == 4);
    CHECK(m(49, 3) == v.back());
  }
  {
    H5File f((dir / "w.h5").string(), H5File::Mode::Create);
    f.write_f64("/wavlm/layer24", v, {50, 4});
  }
  FeatureMatrix h = read_precomputed_features((dir / "w.h5").string(), "/wavlm/layer24");
  CHECK(h(10, 2) == v[42]);
  CHECK_THROWS_WITH(read_precomputed_features((dir / "w.h5").string()), Catch::Contains("w.h5"));
  write_npy((dir / "flat.npy").string(), {200}, v, false);
  CHECK_THROWS_WITH(read_precomputed_features((dir / "flat.npy").string()), Catch::Contains("flat.npy"));
  CHECK_THROWS_WITH(read_precomputed_features((dir / "x.txt").string()), Catch::Contains("x.txt"));
}

TEST_CASE("precomputed features: whole-file 50 -> 20 fps and the duration check", "[audio]") {
  FeatureMatrix src(500, 1);  // 10 s at 50 fps, value = time in s
  for (int i = 0; i < 500; ++i) src(i, 0) = i / 50.0;
  FeatureMatrix out = precomputed_to_motion_rate(src, 50, 20, 200, "clip");
  REQUIRE(out.rows() == 200);
  CHECK(out(0, 0) == 0.0);
  CHECK(out(199, 0) == Approx(9.98));
  CHECK(std::abs(out(100, 0) - 100 / 20.0) < 0.03);  // within a source frame of the true time
  CHECK_THROWS_WITH(precomputed_to_motion_rate(src, 50, 20, 400, "clip 007"), Catch::Contains("clip 007"));
}
