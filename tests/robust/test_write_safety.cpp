// Writes that fail leave nothing behind: temporaries of failed and of killed writers are
// removed, the previous file stays intact, and a full disk is a clean error (on a small
// tmpfs, where this machine lets the test mount one).
#include <fcntl.h>
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <cstdlib>
#include <sstream>

#include "robust_util.hpp"
#include "data/bvh.hpp"
#include "data/csv_matrix.hpp"
#include "data/word_timings.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"
#include "apps/tiny_dataset.hpp"

using namespace dgtest;

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A tmpfs of `mib` MiB mounted for the test's lifetime. Where mounting is not allowed (not
// root, or a sandbox) unavailable() is true and the test skips its disk-full part with a note.
struct SmallDisk {
  std::string dir;
  bool mounted = false;
  SmallDisk(const std::string& d, int mib) : dir(d) {
    fs::create_directories(dir);
    const std::string opts = "size=" + std::to_string(mib) + "m";
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
  // True, with a warning naming why the test skips, where the tmpfs could not be mounted.
  bool unavailable() const {
    if (!mounted) WARN("skipped: cannot mount a tmpfs here (needs root outside a sandbox): the disk-full case is untested");
    return !mounted;
  }
  uint64_t free_bytes() const {
    struct statvfs s{};
    ::statvfs(dir.c_str(), &s);
    return static_cast<uint64_t>(s.f_bavail) * s.f_frsize;
  }
  // Fills the disk so that about `leave` bytes stay free.
  void fill_leaving(uint64_t leave) {
    fs::remove(dir + "/filler");
    const uint64_t avail = free_bytes();
    if (avail <= leave) return;
    const int fd = ::open((dir + "/filler").c_str(), O_CREAT | O_WRONLY, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::posix_fallocate(fd, 0, static_cast<off_t>(avail - leave)) == 0);
    ::close(fd);
  }
};

std::string tiny_train_config(const std::string& dataset, const std::string& out_dir) {
  return "model:\n  motion_dim: 12\n  n_poses: 22\n  n_seed: 2\n  latent_dim: 32\n  style_latent: 8\n"
         "  audio_latent: 8\n  layers: 1\n  heads: 2\n  ff_size: 32\n  local_heads: 4\n  styles: [A, B, C]\n"
         "data:\n  dataset: " + dataset + "\n  audio_feature: zeggs-logmel81\n  audio_dim: 5\n"
         "train:\n  batch_size: 4\n  lr: 1e-3\n  steps: 1\n  log_every: 1\n  val_every: 0\n"
         "  checkpoint_every: 1\n  keep_last: 5\n  seed: 3\n  output_dir: " + out_dir + "\n";
}

bool says_disk_full(const std::string& out) {
  return out.find("disk full") != std::string::npos || out.find("No space left") != std::string::npos;
}

}  // namespace

TEST_CASE("write_atomically: a failed write leaves neither a temporary nor a changed target", "[robust][write]") {
  const Scratch d("atomic_fail");
  write_text(d / "out.txt", "old");
  expect_error([&] {
    dg::write_atomically(d / "out.txt", [&](const std::string& tmp) {
      write_text(tmp, "half");
      DG_FAIL("writer gave up on ", tmp);
    });
  }, {"writer gave up"});
  CHECK(read_all(d / "out.txt") == "old");
  CHECK(temporaries_in(d.path.string()).empty());
  expect_error([&] { dg::write_atomically(d / "no/such/dir/x.txt", [](const std::string&) {}); },
               {"no/such/dir", "does not exist"});
}

TEST_CASE("write_h5_atomically: an error inside keeps the previous file and removes the temporary", "[robust][write]") {
  const Scratch d("h5_fail");
  dg::write_h5_atomically(d / "a.h5", [](dg::H5File& f) { f.write_i64("/v", {1, 2}, dg::Shape{2}); });
  const std::string before = read_all(d / "a.h5");
  expect_error([&] {
    dg::write_h5_atomically(d / "a.h5", [](dg::H5File& f) {
      f.write_i64("/v", {3, 4}, dg::Shape{2});
      f.write_i64("/v", {5, 6}, dg::Shape{2});  // exists already: an error while the file is open
    });
  }, {"a.h5", "/v"});
  CHECK(read_all(d / "a.h5") == before);
  CHECK(temporaries_in(d.path.string()).empty());
  dg::H5File f(d / "a.h5", dg::H5File::Mode::Read);
  CHECK(f.read_i64("/v") == std::vector<int64_t>{1, 2});
}

TEST_CASE("H5File::close reports success once and a closed file refuses further use", "[robust][write]") {
  const Scratch d("h5_close");
  dg::H5File f(d / "c.h5", dg::H5File::Mode::Create);
  f.write_i64("/v", {7}, dg::Shape{1});
  f.close();
  f.close();  // a second close does nothing
  expect_error([&] { f.write_i64("/w", {1}, dg::Shape{1}); }, {"c.h5", "/w"});
  dg::H5File g(d / "c.h5", dg::H5File::Mode::Read);
  CHECK(g.read_i64("/v") == std::vector<int64_t>{7});
}

TEST_CASE("stale temporaries of dead processes are removed but live writers' and other kinds are kept", "[robust][write]") {
  const Scratch d("stale");
  const pid_t dead = dead_pid();
  const std::string stale_h5 = d / ("ckpt-00000003.h5.tmp." + std::to_string(dead));
  const std::string stale_npy = d / ("x.npy.tmp." + std::to_string(dead));
  const std::string live = d / ("ckpt-00000004.h5.tmp." + std::to_string(getppid()));
  const std::string not_ours = d / "notes.tmp.txt";
  for (const auto& p : {stale_h5, stale_npy, live, not_ours}) write_text(p, "x");
  // Writing an .h5 removes dead writers' .h5 temporaries only.
  dg::write_h5_atomically(d / "new.h5", [](dg::H5File& f) { f.write_i64("/v", {1}, dg::Shape{1}); });
  CHECK_FALSE(fs::exists(stale_h5));
  CHECK(fs::exists(stale_npy));
  CHECK(fs::exists(live));
  CHECK(fs::exists(not_ours));
  // The whole-folder sweep (dg-train's run folder at start) takes every kind.
  const auto removed = dg::remove_stale_temporaries(d.path.string());
  CHECK(removed == std::vector<std::string>{stale_npy});
  CHECK(fs::exists(live));
  CHECK(fs::exists(not_ours));
}

TEST_CASE("dg-train removes a killed run's checkpoint temporary from its run folder on start", "[robust][write][dg-train]") {
  const Scratch d("stale_train");
  dgtest::TinyDataset t;
  dgtest::write_tiny_dataset(d / "data.h5", t);
  fs::create_directories(d / "run");
  const std::string stale = d / ("run/ckpt-00000007.h5.tmp." + std::to_string(dead_pid()));
  write_text(stale, "torn checkpoint");
  write_text(d / "c.yaml", tiny_train_config(d / "data.h5", d / "run"));
  const auto r = run_program("dg-train", "--config " + (d / "c.yaml"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(fs::exists(stale));
  CHECK_THAT(r.output, Catch::Contains("ckpt-00000007.h5.tmp."));  // it says what it removed
  CHECK(fs::exists(d / "run/ckpt-00000001.h5"));
}

TEST_CASE("full disk: a dg-train checkpoint fails cleanly and the previous one stays intact", "[robust][disk][dg-train]") {
  const Scratch d("disk_train");
  SmallDisk disk(d / "disk", 24);
  if (disk.unavailable()) return;
  dgtest::write_tiny_dataset(d / "data.h5");
  const std::string run = disk.dir + "/run";
  write_text(d / "c.yaml", tiny_train_config(d / "data.h5", run));
  const std::string cfg = "--config " + (d / "c.yaml");
  const auto first = run_program("dg-train", cfg);
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  const std::string ckpt1 = run + "/ckpt-00000001.h5", ckpt2 = run + "/ckpt-00000002.h5";
  const std::string good = read_all(ckpt1);
  REQUIRE(good.size() > 8192);
  int failures = 0;
  // From no room at all to almost a checkpoint's worth: the write fails at every stage.
  for (const uint64_t leave : {uint64_t{0}, uint64_t{4096}, uint64_t{16384}, uint64_t(good.size() / 4),
                               uint64_t(good.size() / 2), uint64_t(good.size() * 3 / 4), uint64_t(good.size() - 8192),
                               uint64_t(good.size() - 4096)}) {
    INFO("free bytes left: " << leave);
    disk.fill_leaving(leave);
    const auto r = run_program("dg-train", cfg + " --resume --set train.steps=2");
    INFO(r.output);
    check_no_raw_failure(r.output);
    CHECK(read_all(ckpt1) == good);  // the previous checkpoint, byte for byte
    CHECK(temporaries_in(run).empty());
    if (r.exit_code == 0) {  // there was room after all: a complete checkpoint
      dg::H5File f(ckpt2, dg::H5File::Mode::Read);
      CHECK(f.exists("/model"));
      fs::remove(ckpt2);
      continue;
    }
    ++failures;
    CHECK(r.exit_code == 1);
    CHECK(says_disk_full(r.output));
    CHECK_FALSE(fs::exists(ckpt2));
  }
  CHECK(failures >= 4);
  fs::remove(disk.dir + "/filler");
}

TEST_CASE("write_file_atomically: the exact bytes, binary included, and a missing folder named", "[robust][write]") {
  const Scratch d("whole_file");
  std::string bytes("a\0b\n\xff", 5);
  bytes += std::string(70000, 'x');  // above one write() of a pipe-sized buffer
  dg::write_file_atomically(d / "f.bin", bytes);
  CHECK(read_all(d / "f.bin") == bytes);
  dg::write_file_atomically(d / "f.bin", "short");  // replaces, never appends
  CHECK(read_all(d / "f.bin") == "short");
  CHECK(temporaries_in(d.path.string()).empty());
  expect_error([&] { dg::write_file_atomically(d / "none/f.bin", "x"); }, {"none", "does not exist"});
}

TEST_CASE("full disk: every whole-file writer says why, names the file and leaves the old one", "[robust][disk][write]") {
  const Scratch d("disk_writers");
  SmallDisk disk(d / "disk", 2);
  if (disk.unavailable()) return;
  // Each writer with about 100 kB to write: a BVH of 2000 frames, a matrix, word timings, raw bytes.
  std::string bvh_text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
                         "Zrotation Yrotation Xrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\n"
                         "Frames: 2000\nFrame Time: 0.05\n";
  for (int f = 0; f < 2000; ++f) bvh_text += std::to_string(f) + ".125 1.5 -2.25 10.5 20.25 -30.125\n";
  const dg::Bvh bvh = dg::parse_bvh(bvh_text, "test");
  std::vector<double> values(16000);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.001 * static_cast<double>(i) - 3.7;
  std::vector<dg::TimedWord> words;
  for (int i = 0; i < 4000; ++i) words.push_back({0.25 * i, 0.25 * i + 0.2, "word" + std::to_string(i)});
  const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> writers = {
      {"x.bvh", [&](const std::string& p) { dg::write_bvh(p, bvh); }},
      {"x.npy", [&](const std::string& p) { dg::write_npy(p, dg::Shape{4000, 4}, values); }},
      {"x.csv", [&](const std::string& p) { dg::write_csv_matrix(p, 4000, 4, values); }},
      {"x.tsv", [&](const std::string& p) { dg::write_word_lines(p, words, {"timings"}); }},
      {"x.bin", [&](const std::string& p) { dg::write_file_atomically(p, std::string(100000, 'b')); }}};
  for (const auto& [name, write] : writers) {
    INFO(name);
    const std::string path = disk.dir + "/" + name;
    fs::remove(disk.dir + "/filler");
    dg::write_file_atomically(path, "previous");
    REQUIRE(disk.free_bytes() > 200000);
    write(path);  // there is room: the whole file
    REQUIRE(fs::file_size(path) > 50000);
    dg::write_file_atomically(path, "previous");
    for (const uint64_t leave : {uint64_t{0}, uint64_t{4096}, uint64_t{32768}}) {
      INFO("free bytes left: " << leave);
      disk.fill_leaving(leave);
      expect_error([&] { write(path); }, {path, "No space left on device"});
      CHECK(read_all(path) == "previous");
      CHECK(temporaries_in(disk.dir).empty());
    }
  }
  fs::remove(disk.dir + "/filler");
}

TEST_CASE("full disk: dg-prepare's dataset fails cleanly with no output", "[robust][disk][dg-prepare]") {
  const Scratch d("disk_prepare");
  SmallDisk disk(d / "disk", 24);
  if (disk.unavailable()) return;
  const auto syn = run_program("dg-prepare", "--synthetic " + (d / "syn") + " --train-takes 1 --valid-takes 1 --seconds 6");
  INFO(syn.output);
  REQUIRE(syn.exit_code == 0);
  const std::string out = disk.dir + "/data.h5";
  const auto full = run_program("dg-prepare", (d / "syn") + " -o " + out);
  INFO(full.output);
  REQUIRE(full.exit_code == 0);
  const uint64_t size = fs::file_size(out);
  fs::remove(out);
  for (const uint64_t leave : {uint64_t{0}, uint64_t{4096}, size / 3, size * 2 / 3, size - 4096}) {
    INFO("free bytes left: " << leave << " of the " << size << " needed");
    disk.fill_leaving(leave);
    const auto r = run_program("dg-prepare", (d / "syn") + " -o " + out);
    INFO(r.output);
    check_no_raw_failure(r.output);
    CHECK(r.exit_code == 1);
    CHECK(says_disk_full(r.output));
    CHECK_THAT(r.output, Catch::Contains(out));
    CHECK_THAT(r.output, !Catch::Contains("no training clips"));
    CHECK_FALSE(fs::exists(out));
    CHECK(temporaries_in(disk.dir).empty());
  }
  fs::remove(disk.dir + "/filler");
}
