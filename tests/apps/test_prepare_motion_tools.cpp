// The single-file motion tools: `dg-prepare features` and `dg-prepare bvh`, run as programs.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <algorithm>

#include "data/bvh.hpp"
#include "run_program.hpp"
#include "data/csv_matrix.hpp"
#include "data/motion.hpp"
#include "tensor/npy.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kFixtures = DG_FIXTURES_DIR;
const std::string kProgram = std::string(DG_BINARY_DIR) + "/dg-prepare";

bool ready() {
  if (!fs::exists(kFixtures)) {
    WARN("fixtures not found at " << kFixtures << "; skipping");
    return false;
  }
  if (!fs::exists(kProgram)) {
    WARN(kProgram << " is not built; skipping");
    return false;
  }
  return true;
}

int run(const std::string& args) {
  const std::string cmd = kProgram + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string scratch(const std::string& name) {
  // One folder per process: ctest runs the cases of this file in parallel.
  const fs::path dir = fs::path(DG_BINARY_DIR) / ("test_prepare_motion_tools." + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST_CASE("dg-prepare features writes the reference features (.csv and .npy) and normalises with --stats") {
  if (!ready()) return;
  const std::string bvh = kFixtures + "/golden/synthetic_zeggs_60fps.bvh";
  REQUIRE(run(bvh + " -o " + scratch("f.csv")) != 0);  // no subcommand: not a valid call
  REQUIRE(run("features " + bvh + " -o " + scratch("f.csv")) == 0);
  const dg::CsvMatrix ours = dg::read_csv_matrix(scratch("f.csv"));
  const dg::CsvMatrix ref = dg::read_csv_matrix(kFixtures + "/golden/expected_features_20fps.csv");
  REQUIRE(ours.rows == 41);
  REQUIRE(ours.cols == 1141);
  CHECK(max_abs_diff(ours.values, ref.values) < 1e-3);  // the cm/velocity tolerances; exact checks live in test_data

  REQUIRE(run("features " + bvh + " --fps 60 -o " + scratch("f60.npy")) == 0);
  const dg::NpyArray a = dg::read_npy(scratch("f60.npy"));
  CHECK(a.shape == dg::Shape({121, 1141}));

  REQUIRE(run("features " + bvh + " --stats " + kFixtures + "/stats -o " + scratch("fn.csv")) == 0);
  const dg::CsvMatrix norm = dg::read_csv_matrix(scratch("fn.csv"));
  const dg::CsvMatrix norm_ref = dg::read_csv_matrix(kFixtures + "/golden/expected_features_20fps_normalized.csv");
  CHECK(max_abs_diff(norm.values, norm_ref.values) < 0.05);  // velocity tolerance / 0.01

  // Errors: a missing file, a bad extension, a rate that may not be resampled.
  CHECK(run("features " + scratch("absent.bvh") + " -o " + scratch("x.npy")) == 1);
  CHECK(run("features " + bvh + " -o " + scratch("x.txt")) == 2);  // a usage error
  CHECK(run("features " + kFixtures + "/zeggs_take/067_Speech_2_x_1_0.bvh --no-resample -o " + scratch("x.npy")) == 1);
  CHECK(run("features " + kFixtures + "/zeggs_take/067_Speech_2_x_1_0.bvh --fps 0 -o " + scratch("take.npy")) == 0);
  CHECK(dg::read_npy(scratch("take.npy")).shape == dg::Shape({2065, 1141}));
}

TEST_CASE("dg-prepare bvh reproduces the reference inverse BVHs and accepts normalised input") {
  if (!ready()) return;
  const std::string features = kFixtures + "/golden/expected_features_20fps.csv";
  for (const auto& [flags, expected] : {std::pair<std::string, std::string>{"--reference --upsample repeat", "expected_inverse_nosmooth.bvh"},
                                        {"--reference --upsample repeat --smooth", "expected_inverse_savgol15.bvh"}}) {
    REQUIRE(run("bvh " + features + " " + flags + " -o " + scratch("inv.bvh")) == 0);
    const dg::Motion ours = dg::motion_from_bvh(dg::read_bvh(scratch("inv.bvh")));
    const dg::Motion ref = dg::motion_from_bvh(dg::read_bvh(kFixtures + "/golden/" + expected));
    REQUIRE(ours.frames == ref.frames);
    double rot = 0, pos = 0;
    for (int64_t t = 0; t < ours.frames; ++t) {
      pos = std::max(pos, (ours.pos(t, 0) - ref.pos(t, 0)).cwiseAbs().maxCoeff());
      for (int j = 0; j < ours.joints(); ++j)
        rot = std::max(rot, (dg::quat_to_matrix(ours.rot(t, j)) - dg::quat_to_matrix(ref.rot(t, j))).cwiseAbs().maxCoeff());
    }
    CHECK(pos < 1e-4);
    CHECK(rot < 1e-5);
  }
  // Normalised features with --stats decode to the same motion; slerp upsampling on a given skeleton.
  REQUIRE(run("bvh " + kFixtures + "/golden/expected_features_20fps_normalized.csv --stats " + kFixtures +
              "/stats --upsample slerp --skeleton " + kFixtures + "/golden/synthetic_zeggs_60fps.bvh -o " +
              scratch("inv_norm.bvh")) == 0);
  const dg::Bvh b = dg::read_bvh(scratch("inv_norm.bvh"));
  CHECK(b.frames == 123);
  CHECK(b.joints[1].offset == dg::read_bvh(kFixtures + "/golden/synthetic_zeggs_60fps.bvh").joints[1].offset);
  CHECK(run("bvh " + features + " --upsample cubic -o " + scratch("x.bvh")) == 2);
  fs::remove_all(fs::path(DG_BINARY_DIR) / "test_prepare_motion_tools");
}

TEST_CASE("dg-prepare bvh recognises normalised features and asks for their statistics") {
  if (!ready()) return;
  const std::string raw = kFixtures + "/golden/expected_features_20fps.csv";
  const std::string normalised = kFixtures + "/golden/expected_features_20fps_normalized.csv";
  const auto a = dgtest::run_program("dg-prepare", "bvh " + normalised + " -o " + scratch("a.bvh"));
  CHECK(a.exit_code == 1);
  CHECK(a.output.find("holds normalised features") != std::string::npos);
  CHECK(a.output.find("--stats CK.h5") != std::string::npos);
  CHECK_FALSE(fs::exists(scratch("a.bvh")));
  const auto b = dgtest::run_program("dg-prepare", "bvh " + raw + " --stats " + kFixtures + "/stats -o " + scratch("b.bvh"));
  CHECK(b.exit_code == 1);
  CHECK(b.output.find("holds raw features") != std::string::npos);
  // --assume overrides the recognition; the default upsampling interpolates (no repeated poses).
  REQUIRE(run("bvh " + raw + " --assume raw -o " + scratch("c.bvh")) == 0);
  const dg::Bvh c = dg::read_bvh(scratch("c.bvh"));
  int64_t repeated = 0;
  for (int64_t t = 1; t < c.frames; ++t)
    repeated += std::equal(c.motion.begin() + t * c.channels, c.motion.begin() + (t + 1) * c.channels,
                           c.motion.begin() + (t - 1) * c.channels);
  CHECK(repeated < c.frames / 10);
  REQUIRE(run("bvh " + raw + " --upsample repeat -o " + scratch("d.bvh")) == 0);
  const dg::Bvh d = dg::read_bvh(scratch("d.bvh"));
  repeated = 0;
  for (int64_t t = 1; t < d.frames; ++t)
    repeated += std::equal(d.motion.begin() + t * d.channels, d.motion.begin() + (t + 1) * d.channels,
                           d.motion.begin() + (t - 1) * d.channels);
  CHECK(repeated >= 2 * d.frames / 3 - 2);  // the reference holds each pose for 3 frames
}
