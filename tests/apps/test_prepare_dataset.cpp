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

namespace {
// Copies a synthetic set's takes (written once per test) into `layout`: {subfolder: stems}.
void copy_takes(const fs::path& from, const fs::path& to, const std::string& sub, const std::vector<std::string>& stems,
                bool with_wav = true) {
  fs::create_directories(to / sub);
  for (const std::string& stem : stems) {
    for (const char* split : {"train", "valid"}) {
      if (!fs::exists(from / split / (stem + ".bvh"))) continue;
      fs::copy_file(from / split / (stem + ".bvh"), to / sub / (stem + ".bvh"));
      if (with_wav) fs::copy_file(from / split / (stem + ".wav"), to / sub / (stem + ".wav"));
    }
  }
}

dg::DatasetInfo info_of(const fs::path& h5) {
  dg::H5File f(h5.string(), dg::H5File::Mode::Read);
  return dg::read_dataset_info(f);
}

// The clips of the valid split.
std::vector<std::string> valid_clips(const fs::path& h5) {
  dg::H5File f(h5.string(), dg::H5File::Mode::Read);
  std::vector<std::string> out;
  for (const std::string& name : dg::read_dataset_info(f).clip_names)
    if (f.attr_string("/clips/" + name, "split") == "valid") out.push_back(name);
  return out;
}
}  // namespace

TEST_CASE("dg-prepare reads ZeroEGGS' trimmed/{train,test}, holds out a split of flat folders, notes what it skips") {
  const fs::path d = scratch("layouts");
  REQUIRE(dgtest::run_program("dg-prepare", "--synthetic " + (d / "syn").string() +
                                                " --train-takes 2 --valid-takes 1 --seconds 5").exit_code == 0);
  const std::vector<std::string> happy = {"001_Happy_0", "002_Happy_1", "003_Happy_2"};
  const std::vector<std::string> sad = {"021_Sad_0", "022_Sad_1", "023_Sad_2"};
  std::vector<std::string> all = happy;
  all.insert(all.end(), sad.begin(), sad.end());
  const std::string keep = " --styles Happy,Sad -o ";

  SECTION("train/ + test/: test is the valid split; other folders are skipped with a note") {
    copy_takes(d / "syn", d / "zeggs", "train", {"001_Happy_0", "002_Happy_1", "021_Sad_0", "022_Sad_1"});
    copy_takes(d / "syn", d / "zeggs", "test", {"003_Happy_2", "023_Sad_2"});
    fs::create_directories(d / "zeggs" / "extras");
    const auto r = dgtest::run_program("dg-prepare", (d / "zeggs").string() + keep + (d / "z.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("skipped the folder " + (d / "zeggs" / "extras").string()) != std::string::npos);
    CHECK(info_of(d / "z.h5").clip_names.size() == 6);
    CHECK(valid_clips(d / "z.h5") == std::vector<std::string>{"003_Happy_2", "023_Sad_2"});
  }
  SECTION("a flat folder gets a deterministic held-out split per style") {
    copy_takes(d / "syn", d / "flat", "", all);
    const auto r = dgtest::run_program("dg-prepare", (d / "flat").string() + keep + (d / "f.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("2 of 6 clips held out for valid (--valid-fraction 0.1") != std::string::npos);
    // One per style (at least one of a style's clips), the middle one of its three names.
    CHECK(valid_clips(d / "f.h5") == std::vector<std::string>{"002_Happy_1", "022_Sad_1"});
    REQUIRE(dgtest::run_program("dg-prepare", (d / "flat").string() + keep + (d / "f2.h5").string()).exit_code == 0);
    CHECK(valid_clips(d / "f2.h5") == valid_clips(d / "f.h5"));
    const auto none = dgtest::run_program("dg-prepare", (d / "flat").string() + " --valid-fraction 0" + keep + (d / "f3.h5").string());
    CHECK(none.exit_code == 0);
    CHECK(none.output.find("the valid split is empty") != std::string::npos);
  }
  SECTION("a take without its speech is reported and skipped like any failing clip; --strict stops") {
    copy_takes(d / "syn", d / "nowav", "train", all);
    copy_takes(d / "syn", d / "nowav", "valid", {"099_Sad_9"});
    fs::copy_file(d / "syn" / "train" / "001_Happy_0.bvh", d / "nowav" / "valid" / "099_Sad_9.bvh");
    const auto r = dgtest::run_program("dg-prepare", (d / "nowav").string() + keep + (d / "w.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("skipped clip 099_Sad_9") != std::string::npos);
    CHECK(r.output.find("099_Sad_9.bvh has no speech file beside it") != std::string::npos);
    CHECK(info_of(d / "w.h5").clip_names.size() == 6);
    const auto strict = dgtest::run_program("dg-prepare", (d / "nowav").string() + " --strict" + keep + (d / "s.h5").string());
    CHECK(strict.exit_code == 1);
    CHECK_FALSE(fs::exists(d / "s.h5"));
  }
  SECTION("every problem at once, each naming its fix") {
    copy_takes(d / "syn", d / "speech", "", {"001_Happy_0"});
    fs::rename(d / "speech" / "001_Happy_0.bvh", d / "speech" / "067_Speech_2.bvh");
    fs::rename(d / "speech" / "001_Happy_0.wav", d / "speech" / "067_Speech_2.wav");
    const auto r = dgtest::run_program("dg-prepare", (d / "speech").string() + " --valid nostem -o " + (d / "x.h5").string());
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("2 problems:") != std::string::npos);
    CHECK(r.output.find("--valid: no take is named 'nostem' (the names are the .bvh file stems, e.g. 067_Speech_2)") !=
          std::string::npos);
    CHECK(r.output.find("the clips' styles are Speech (1)") != std::string::npos);
    CHECK(r.output.find("--styles all or --styles Speech") != std::string::npos);
    CHECK_FALSE(fs::exists(d / "x.h5"));
    const auto ok = dgtest::run_program("dg-prepare", (d / "speech").string() + " --styles Speech -o " + (d / "x.h5").string());
    INFO(ok.output);
    CHECK(ok.exit_code == 0);
  }
}
