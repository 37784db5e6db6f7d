// Data order: seeded per-epoch shuffles, drop-last batches, and an exactly restorable state.
#include <catch2/catch.hpp>
#include <set>

#include "diffusion/window_sampler.hpp"

using namespace dg;

TEST_CASE("window sampler: every epoch is a permutation, batches drop the tail", "[diffusion]") {
  WindowSampler s(23, 5, 11);
  CHECK(s.batches_per_epoch() == 4);
  for (int epoch = 0; epoch < 3; ++epoch) {
    std::set<int64_t> seen;
    for (int b = 0; b < 4; ++b) {
      const auto batch = s.next_batch();
      REQUIRE(batch.size() == 5);
      CHECK(s.epoch() == epoch);
      for (int64_t w : batch) {
        CHECK(w >= 0);
        CHECK(w < 23);
        CHECK(seen.insert(w).second);  // no window twice within an epoch
      }
    }
    CHECK(seen.size() == 20);  // 3 windows dropped per epoch
  }
  // Epochs differ; seeds differ.
  CHECK(WindowSampler::permutation(23, 11, 0) != WindowSampler::permutation(23, 11, 1));
  CHECK(WindowSampler::permutation(23, 11, 0) != WindowSampler::permutation(23, 12, 0));
  CHECK(WindowSampler::permutation(23, 11, 2) == WindowSampler::permutation(23, 11, 2));
}

TEST_CASE("window sampler: restoring (epoch, cursor) continues with the same batches", "[diffusion]") {
  WindowSampler a(50, 8, 3);
  for (int i = 0; i < 9; ++i) a.next_batch();  // into the second epoch (6 batches per epoch)
  WindowSampler b(50, 8, 3);
  b.set_state(a.epoch(), a.cursor());
  for (int i = 0; i < 10; ++i) CHECK(a.next_batch() == b.next_batch());
  CHECK_THROWS_WITH(b.set_state(0, 7), Catch::Contains("invalid data-order state"));
  CHECK_THROWS_WITH(WindowSampler(4, 5, 0), Catch::Contains("fewer than one batch of 5"));
}

TEST_CASE("window sampler: the shuffle is unbiased", "[diffusion]") {
  // Over many epochs every window appears at position 0 about equally often.
  const int64_t n = 8, epochs = 8000;
  std::vector<int> first(n, 0);
  for (int64_t e = 0; e < epochs; ++e) ++first[static_cast<size_t>(WindowSampler::permutation(n, 5, e)[0])];
  for (int c : first) CHECK(std::abs(c - 1000) < 4 * 30);  // σ = √(8000·1/8·7/8) ≈ 30
}
