// The run directory's checkpoint files: naming, listing by step, keeping the last K.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "diffusion/checkpoint_files.hpp"

using namespace dg;
namespace fs = std::filesystem;

TEST_CASE("checkpoint files: names, latest, and keep-last-K", "[diffusion]") {
  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_tmp" / "checkpoint_files";
  fs::remove_all(dir);
  CHECK(list_checkpoints(dir.string()).empty());
  CHECK(latest_checkpoint(dir.string()).empty());
  fs::create_directories(dir);
  CHECK(checkpoint_file_name(1500) == "ckpt-00001500.h5");
  for (int64_t step : {500, 1500, 1000, 100000000}) std::ofstream(dir / checkpoint_file_name(step)) << "x";
  // Ignored: temporaries of an interrupted write and unrelated files.
  std::ofstream(dir / "ckpt-00002000.h5.tmp123") << "x";
  std::ofstream(dir / "ckpt-abc.h5") << "x";
  std::ofstream(dir / "log.jsonl") << "x";
  const auto all = list_checkpoints(dir.string());
  REQUIRE(all.size() == 4);
  CHECK(all[0].step == 500);
  CHECK(all[1].step == 1000);
  CHECK(all[3].step == 100000000);
  CHECK(fs::path(latest_checkpoint(dir.string())).filename() == "ckpt-100000000.h5");
  // A run at step 1000 keeping 1: the later checkpoints are not its own and stay.
  CHECK(prune_checkpoints(dir.string(), 1, 1000) == std::vector<std::string>{(dir / "ckpt-00000500.h5").string()});
  REQUIRE(list_checkpoints(dir.string()).size() == 3);
  std::ofstream(dir / checkpoint_file_name(500)) << "x";
  const auto removed = prune_checkpoints(dir.string(), 2, 100000000);
  CHECK(removed.size() == 2);
  const auto left = list_checkpoints(dir.string());
  REQUIRE(left.size() == 2);
  CHECK(left[0].step == 1500);
  CHECK(fs::exists(dir / "log.jsonl"));
  CHECK(prune_checkpoints(dir.string(), 5, 100000000).empty());
  CHECK_THROWS(prune_checkpoints(dir.string(), 0, 100000000));
  fs::remove_all(dir);
}
