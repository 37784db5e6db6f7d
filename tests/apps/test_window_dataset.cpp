// WindowDataset: streamed batches equal in-memory ones bit for bit; auto picks by size; bad
// data is reported whatever the loading.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "tiny_dataset.hpp"
#include "train/emotion_seeds.hpp"
#include "train/window_dataset.hpp"

using namespace dg;
namespace fs = std::filesystem;

namespace {
// 4 clips of 50 frames (the last one valid), 7-d motion, 3-d speech, 2-d text, 2 styles;
// windows of 12, stride 5.
std::string write_dataset(const std::string& name) {
  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_tmp";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  dgtest::write_tiny_dataset(path, {.clips = 4, .frames = 50, .motion_dim = 7, .audio_dim = 3, .text_dim = 2,
                                    .window = 12, .stride = 5, .styles = {"Happy", "Sad"}});
  return path;
}
}  // namespace

TEST_CASE("window dataset: streamed batches equal the in-memory ones bit for bit") {
  const std::string path = write_dataset("window_dataset.h5");
  const std::vector<std::string> styles = {"Sad", "Happy"};  // the model's order, not the file's
  const WindowDataset memory(path, "train", styles, 12, true, DataLoading::Memory);
  const WindowDataset stream(path, "train", styles, 12, true, DataLoading::Stream);
  const WindowDataset automatic(path, "train", styles, 12, true);
  CHECK_FALSE(memory.streaming());
  CHECK(stream.streaming());
  CHECK_FALSE(automatic.streaming());  // a few KB: auto keeps it in memory
  CHECK(memory.clip_bytes() == 3 * 50 * (7 + 3 + 2) * static_cast<int64_t>(sizeof(real)));
  REQUIRE(memory.size() == stream.size());
  REQUIRE(memory.size() > 10);
  std::vector<int64_t> ids;
  for (int64_t i = memory.size() - 1; i >= 0; i -= 2) ids.push_back(i);
  const TrainBatch a = memory.batch(ids), b = stream.batch(ids);
  CHECK(a.motion.to_vector() == b.motion.to_vector());
  CHECK(a.audio.to_vector() == b.audio.to_vector());
  CHECK(a.text.to_vector() == b.text.to_vector());
  CHECK(a.style.to_vector() == b.style.to_vector());
  // The motion is normalised: over all windows each feature is near zero mean.
  std::vector<int64_t> all(static_cast<size_t>(memory.size()));
  for (int64_t i = 0; i < memory.size(); ++i) all[static_cast<size_t>(i)] = i;
  const TrainBatch every = stream.batch(all);
  double mean0 = 0;
  for (int64_t r = 0; r < every.motion.numel() / 7; ++r) mean0 += every.motion[r * 7];
  CHECK(std::abs(mean0 / (every.motion.numel() / 7)) < 0.5);
  // Style one-hot in the model's order (Sad, Happy).
  CHECK(a.style.dim(1) == 2);
}

TEST_CASE("window dataset: bad requests and unknown loadings are errors in both modes") {
  const std::string path = write_dataset("window_dataset_errors.h5");
  for (DataLoading l : {DataLoading::Memory, DataLoading::Stream}) {
    const WindowDataset d(path, "valid", {"Happy", "Sad"}, 12, false, l);
    CHECK_THROWS_WITH(d.batch({d.size()}), Catch::Contains("outside the split"));
    CHECK_THROWS_WITH(WindowDataset(path, "valid", {"Happy"}, 12, false, l), Catch::Contains("not one of the model's styles"));
    CHECK_THROWS_WITH(WindowDataset(path, "test", {"Happy", "Sad"}, 12, false, l), Catch::Contains("has no 'test' split"));
  }
  CHECK_THROWS_WITH(parse_data_loading("lazy"), Catch::Contains("expected auto, memory or stream"));
}

TEST_CASE("emotion seeds: each style's mean of its windows' first frames, in the model's order") {
  const std::string path = write_dataset("window_dataset_seeds.h5");
  const std::vector<std::string> styles = {"Sad", "Happy", "Old"};  // Old has no clip: zeros
  const WindowDataset d(path, "train", styles, 12, false, DataLoading::Stream);
  const int64_t N = 3, D = 7;
  const Tensor means = emotion_seed_means(d, N, 3);  // (S, N, D)
  REQUIRE(means.shape() == Shape({3, N, D}));
  std::vector<int64_t> all(static_cast<size_t>(d.size()));
  for (int64_t i = 0; i < d.size(); ++i) all[static_cast<size_t>(i)] = i;
  const TrainBatch b = d.batch(all);
  std::vector<double> sum(3 * N * D, 0.0);
  std::vector<int> count(3, 0);
  for (int64_t i = 0; i < b.batch(); ++i) {
    const int s = b.style[i * 3] > 0.5 ? 0 : b.style[i * 3 + 1] > 0.5 ? 1 : 2;
    ++count[s];
    for (int64_t k = 0; k < N * D; ++k) sum[s * N * D + k] += b.motion[i * 12 * D + k];
  }
  REQUIRE(count[0] > 0);
  REQUIRE(count[1] > 0);
  REQUIRE(count[2] == 0);
  double worst = 0, spread = 0;
  for (int s = 0; s < 3; ++s)
    for (int64_t k = 0; k < N * D; ++k) {
      const double expect = count[s] ? sum[s * N * D + k] / count[s] : 0.0;
      worst = std::max(worst, std::fabs(double(means[s * N * D + k]) - expect));
      if (s == 0) spread = std::max(spread, std::fabs(double(means[k]) - double(means[N * D + k])));
    }
  CHECK(worst < 1e-5);
  CHECK(spread > 1e-3);  // the two styles' seeds differ
  CHECK_THROWS_WITH(emotion_seed_means(d, 13, 3), Catch::Contains("shorter than"));
}
