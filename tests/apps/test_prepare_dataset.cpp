// dg-prepare as a program: --synthetic + dataset build, the speech tool, and error exits.
#include <catch2/catch.hpp>
#include <filesystem>

#include "data/dataset_file.hpp"
#include "run_program.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(DG_BINARY_DIR) / "test_prepare_dataset" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("dg-prepare --synthetic DIR -o data.h5 writes the files, the dataset and a summary") {
  const fs::path d = scratch("synthetic");
  const auto r = dgtest::run_program("dg-prepare", "--synthetic " + (d / "syn").string() +
                                                       " --train-takes 1 --valid-takes 1 --seconds 5 -o " +
                                                       (d / "data.h5").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::exists(d / "syn" / "train" / "041_Neutral_0.bvh"));
  CHECK(fs::exists(d / "syn" / "valid" / "042_Neutral_1.wav"));
  CHECK(r.output.find("Relaxed") != std::string::npos);
  CHECK(r.output.find("throughput:") != std::string::npos);
  dg::H5File f((d / "data.h5").string(), dg::H5File::Mode::Read);
  const dg::DatasetInfo info = dg::read_dataset_info(f);
  CHECK(info.clip_names.size() == 12);
  CHECK(info.train_windows == 6);  // 100 frames: one window each
  CHECK(info.header.config_yaml.find("mode: trimmed") != std::string::npos);
}

TEST_CASE("dg-prepare audio writes the 81-d feature and bad input exits non-zero naming the file") {
  const fs::path d = scratch("audio");
  auto r = dgtest::run_program("dg-prepare", "--synthetic " + (d / "syn").string() + " --train-takes 1 --valid-takes 0 --seconds 5");
  REQUIRE(r.exit_code == 0);
  r = dgtest::run_program("dg-prepare", "audio " + (d / "syn" / "train" / "001_Happy_0.wav").string() + " -o " +
                                            (d / "a.npy").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const dg::NpyArray a = dg::read_npy((d / "a.npy").string());
  CHECK(a.shape == dg::Shape({100, 81}));
  r = dgtest::run_program("dg-prepare", "audio " + (d / "missing.wav").string() + " -o " + (d / "b.npy").string());
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("missing.wav") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "b.npy"));
  r = dgtest::run_program("dg-prepare", (d / "nothing-here").string() + " -o " + (d / "c.h5").string());
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("nothing-here") != std::string::npos);
}
