// The exponential moving average of the weights: its update rule with the warm-up of the
// decay, swapping it in and out, and its errors.
#include <catch2/catch.hpp>

#include "nn/weight_average.hpp"

using namespace dg;
using Catch::Matchers::Contains;

TEST_CASE("weight average: a <- d a + (1 - d) w with d = min(decay, (1 + s) / (10 + s))", "[nn]") {
  Var w = Var::parameter(Tensor::from({2, 2}, {1, 2, 3, 4}, "w"));
  Var b = Var::parameter(Tensor::from({3}, {0, 0, 0}, "b"));
  WeightAverage avg({{"w", w}, {"b", b}}, 0.5);
  CHECK(avg.factor(1) == Approx(2.0 / 11));
  CHECK(avg.factor(8) == 0.5);  // 9/18 = 0.5 = the decay
  CHECK(avg.factor(1000) == 0.5);
  // The average starts at the weights; three steps of new weights.
  std::vector<double> a = {1, 2, 3, 4}, ab = {0, 0, 0};
  for (int64_t step = 1; step <= 3; ++step) {
    for (int i = 0; i < 4; ++i) w.value()[i] = static_cast<real>(10 * step + i);
    for (int i = 0; i < 3; ++i) b.value()[i] = static_cast<real>(-step);
    avg.update(step);
    const double d = avg.factor(step);
    for (int i = 0; i < 4; ++i) a[i] = d * a[i] + (1 - d) * (10 * step + i);
    for (int i = 0; i < 3; ++i) ab[i] = d * ab[i] + (1 - d) * (-step);
  }
  const auto copies = avg.other_copies();
  REQUIRE(copies.size() == 2);
  CHECK(copies[0].first == "w");
  for (int i = 0; i < 4; ++i) CHECK(copies[0].second[i] == Approx(a[i]).epsilon(1e-6));
  for (int i = 0; i < 3; ++i) CHECK(copies[1].second[i] == Approx(ab[i]).epsilon(1e-6));
  // swap() puts the averages into the parameters and the live weights aside; twice: as before.
  avg.swap();
  CHECK(avg.swapped());
  for (int i = 0; i < 4; ++i) CHECK(w.value()[i] == Approx(a[i]).epsilon(1e-6));
  CHECK(avg.other_copies()[0].second[2] == 32);
  CHECK_THROWS_WITH(avg.update(4), Contains("while the averages are in the model"));
  avg.swap();
  CHECK_FALSE(avg.swapped());
  CHECK(w.value()[2] == 32);
  // reset_to_weights: the averages become the current weights.
  avg.reset_to_weights();
  CHECK(avg.other_copies()[0].second[3] == 33);
}

TEST_CASE("weight average: the decay must be in (0, 1)", "[nn]") {
  Var w = Var::parameter(Tensor::zeros({2}));
  CHECK_THROWS_WITH(WeightAverage({{"w", w}}, 1.0), Contains("(0, 1)"));
  CHECK_THROWS_WITH(WeightAverage({{"w", w}}, 0.0), Contains("(0, 1)"));
  CHECK_THROWS_WITH(WeightAverage({{"w", w}}, 0.9).factor(0), Contains("count from 1"));
}
