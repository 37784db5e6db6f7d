// The learning-rate schedule: its factor at the points that define it, and its errors.
#include <catch2/catch.hpp>

#include <cmath>

#include "nn/lr_schedule.hpp"

using namespace dg;
using Catch::Matchers::Contains;

TEST_CASE("lr schedule: constant is 1 after the warm-up, which ramps linearly", "[nn]") {
  const LrSchedule none;
  CHECK(none.factor(1) == 1.0);
  CHECK(none.factor(1000000) == 1.0);
  const LrSchedule warm{LrDecay::Constant, 0.0, 4, 100};
  CHECK(warm.factor(1) == 0.25);
  CHECK(warm.factor(2) == 0.5);
  CHECK(warm.factor(4) == 1.0);
  CHECK(warm.factor(5) == 1.0);
  CHECK(warm.factor(100) == 1.0);
  CHECK_THROWS_WITH(warm.factor(0), Contains("count from 1"));
}

TEST_CASE("lr schedule: cosine falls from 1 to the final fraction over the steps after the warm-up", "[nn]") {
  const LrSchedule s{LrDecay::Cosine, 0.1, 10, 110};
  CHECK(s.factor(5) == 0.5);                                   // warm-up
  CHECK(s.factor(10) == 1.0);                                  // its end: the peak
  CHECK(s.factor(60) == Approx(0.55).epsilon(1e-12));          // half-way: (1 + F) / 2
  CHECK(s.factor(35) == Approx(0.1 + 0.9 * 0.5 * (1 + std::cos(M_PI * 0.25))).epsilon(1e-12));
  CHECK(s.factor(110) == 0.1);                                 // the last step
  CHECK(s.factor(500) == 0.1);                                 // beyond it
  for (int64_t k = 11; k <= 110; ++k) CHECK(s.factor(k) < s.factor(k - 1));  // strictly falling
  const LrSchedule no_warm{LrDecay::Cosine, 0.0, 0, 4};
  CHECK(no_warm.factor(1) == Approx(0.5 * (1 + std::cos(M_PI * 0.25))).epsilon(1e-12));
  CHECK(no_warm.factor(4) == 0.0);
}

TEST_CASE("lr schedule: names", "[nn]") {
  CHECK(parse_lr_decay("cosine", "x") == LrDecay::Cosine);
  CHECK(parse_lr_decay("constant", "x") == LrDecay::Constant);
  CHECK(std::string(lr_decay_name(LrDecay::Cosine)) == "cosine");
  CHECK_THROWS_WITH(parse_lr_decay("linear", "run.yaml: train.lr_decay"),
                    Contains("run.yaml: train.lr_decay") && Contains("'linear'") && Contains("constant | cosine"));
}
