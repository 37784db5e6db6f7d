// Normalisation statistics: accumulation over clips, the 0.01 floor, HDF5 and CSV storage.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "data/csv_matrix.hpp"
#include "data/norm_stats.hpp"
#include "data/skeleton.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"

using namespace dg;

namespace {
// A clip of `frames` rows of 3 columns: a large constant offset plus a small varying part, and
// a constant column (std 0).
std::vector<double> clip(int frames, double phase) {
  std::vector<double> v;
  for (int t = 0; t < frames; ++t) v.insert(v.end(), {1e8 + std::sin(t + phase), 85.0 + 0.001 * t, 7.0});
  return v;
}
}  // namespace

TEST_CASE("normalisation statistics: population mean and std over many clips, exact with large offsets") {
  NormStatsAccumulator acc(3);
  std::vector<double> all;
  for (int k = 0; k < 5; ++k) {
    const std::vector<double> c = clip(50 + 13 * k, 0.7 * k);
    acc.add(c);
    all.insert(all.end(), c.begin(), c.end());
  }
  const NormStats s = acc.finish();
  const int64_t n = static_cast<int64_t>(all.size()) / 3;
  CHECK(acc.frames() == n);
  for (int c = 0; c < 3; ++c) {
    // Two-pass reference in long double.
    long double mean = 0, m2 = 0;
    for (int64_t t = 0; t < n; ++t) mean += all[t * 3 + c];
    mean /= n;
    for (int64_t t = 0; t < n; ++t) m2 += (all[t * 3 + c] - mean) * (all[t * 3 + c] - mean);
    CHECK(s.mean[c] == Approx(static_cast<double>(mean)).epsilon(1e-15));
    CHECK(s.std[c] == Approx(static_cast<double>(std::sqrt(m2 / n))).epsilon(1e-9).margin(1e-15));
  }
  CHECK(s.std[2] == 0.0);
  CHECK_THROWS_AS(NormStatsAccumulator(3).finish(), Error);
}

TEST_CASE("normalisation divides by max(std, 0.01) and denormalisation inverts it") {
  NormStats s;
  s.mean = {1.0, 2.0, 3.0};
  s.std = {2.0, 0.001, 0.0};
  std::vector<double> v = {5.0, 2.5, 3.25};
  s.normalize(v);
  CHECK(v[0] == 2.0);
  CHECK(v[1] == Approx(50.0));  // (2.5 − 2) / 0.01
  CHECK(v[2] == Approx(25.0));
  s.denormalize(v);
  CHECK(v[0] == Approx(5.0));
  CHECK(v[1] == Approx(2.5));
  CHECK(v[2] == Approx(3.25));
  std::vector<double> bad = {1.0, 2.0};
  CHECK_THROWS_AS(s.normalize(bad), Error);
}

TEST_CASE("normalisation statistics and the skeleton round-trip through HDF5 and CSV") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_motion_stats";
  fs::remove_all(dir);
  fs::create_directories(dir);
  NormStats s;
  s.mean = {0.1, -2.5e-7, 1e8 + 0.5};
  s.std = {1.0 / 3, 0.0, 12.25};
  s.std_floor = 0.02;
  const std::string h5 = (dir / "data.h5").string();
  const Skeleton skel = zeggs_skeleton();
  {
    H5File f(h5, H5File::Mode::Create);
    write_norm_stats(f, "/stats/motion", s);
    write_skeleton(f, "/skeleton", skel);
  }
  {
    H5File f(h5, H5File::Mode::Read);
    const NormStats r = read_norm_stats(f, "/stats/motion");
    CHECK(r.mean == s.mean);
    CHECK(r.std == s.std);
    CHECK(r.std_floor == 0.02);
    CHECK(read_skeleton(f, "/skeleton") == skel);
  }
  CHECK(load_norm_stats(h5).mean == s.mean);
  CHECK(load_norm_stats(h5 + ":/stats/motion").std == s.std);
  CHECK_THROWS_AS(load_norm_stats(h5 + ":/nowhere"), Error);

  write_norm_stats_csv((dir / "mean.csv").string(), (dir / "std.csv").string(), s);
  const NormStats c = load_norm_stats(dir.string());
  CHECK(c.mean == s.mean);  // shortest round-trip formatting is exact
  CHECK(c.std == s.std);
  CHECK(c.std_floor == 0.01);  // CSV carries no floor: the SPEC's default
  CHECK_THROWS_WITH(load_norm_stats((dir / "absent").string()), Catch::Contains("do not exist"));
  fs::remove_all(dir);
}

TEST_CASE("CSV matrices: ragged rows and bad numbers name file and line") {
  namespace fs = std::filesystem;
  const std::string path = (fs::path(DG_BINARY_DIR) / "test_csv_matrix.csv").string();
  write_csv_matrix(path, 2, 2, {1.5, -2, 3e-300, 4});
  const CsvMatrix m = read_csv_matrix(path);
  CHECK(m.rows == 2);
  CHECK(m.at(1, 0) == 3e-300);
  { std::ofstream(path) << "1,2\n3\n"; }
  CHECK_THROWS_WITH(read_csv_matrix(path), Catch::Contains(path + ":2:"));
  { std::ofstream(path) << "1,2\n3,x\n"; }
  CHECK_THROWS_WITH(read_csv_matrix(path), Catch::Contains(path + ":2:") && Catch::Contains("'x'"));
  fs::remove(path);
}
