// Condition dropout: independent Bernoulli masks for style and seed with the configured rates.
#include <catch2/catch.hpp>
#include <cmath>

#include "diffusion/condition_masks.hpp"

using namespace dg;

TEST_CASE("condition masks: rates, independence and determinism", "[diffusion]") {
  Generator g(2024);
  const int64_t n = 200000;
  const ConditionMasks m = sample_condition_masks(n, 0.1, 0.1, g);
  REQUIRE(m.style_keep.shape() == Shape({n}));
  REQUIRE(m.seed_keep.shape() == Shape({n}));
  int64_t drop_style = 0, drop_seed = 0, drop_both = 0;
  for (int64_t i = 0; i < n; ++i) {
    REQUIRE((m.style_keep[i] == 0 || m.style_keep[i] == 1));
    REQUIRE((m.seed_keep[i] == 0 || m.seed_keep[i] == 1));
    drop_style += m.style_keep[i] == 0;
    drop_seed += m.seed_keep[i] == 0;
    drop_both += m.style_keep[i] == 0 && m.seed_keep[i] == 0;
  }
  // p = 0.1: σ of the count = √(n·0.09) ≈ 134; 5σ bounds.
  CHECK(std::abs(drop_style - 20000) < 670);
  CHECK(std::abs(drop_seed - 20000) < 670);
  // Independent: both dropped with p² = 0.01 (σ ≈ 44), not 0 (exclusive) or 0.1 (joint).
  CHECK(std::abs(drop_both - 2000) < 225);

  Generator a(5), b(5);
  const auto ma = sample_condition_masks(64, 0.3, 0.6, a), mb = sample_condition_masks(64, 0.3, 0.6, b);
  CHECK(ma.style_keep.to_vector() == mb.style_keep.to_vector());
  CHECK(ma.seed_keep.to_vector() == mb.seed_keep.to_vector());
  CHECK(a.offset() == 128);  // B draws for style, then B for seed

  Generator c(1);
  const auto none = sample_condition_masks(100, 0.0, 1.0, c);
  for (int64_t i = 0; i < 100; ++i) {
    CHECK(none.style_keep[i] == 1);
    CHECK(none.seed_keep[i] == 0);
  }
}
