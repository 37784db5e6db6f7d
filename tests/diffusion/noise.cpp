// Paired Box–Muller noise: equal to its reference, N(0, 1) statistics, counter advance.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "diffusion/noise.hpp"

using namespace dg;

TEST_CASE("paired normal noise matches its reference and has N(0,1) statistics", "[diffusion]") {
  const int64_t n = 400001;  // odd: the last pair is half used
  std::vector<real> fast(static_cast<size_t>(n)), ref(static_cast<size_t>(n));
  Generator a(77), b(77);
  a.set_state(77, 12345);
  b.set_state(77, 12345);
  fill_normal_pairs(a, fast.data(), n);
  fill_normal_pairs_ref(b, ref.data(), n);
  CHECK(fast == ref);
  CHECK(a.offset() == 12345 + (n + 1) / 2);
  CHECK(b.offset() == a.offset());
  double s1 = 0, s2 = 0, s4 = 0, pair_corr = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double v = fast[static_cast<size_t>(i)];
    s1 += v;
    s2 += v * v;
    s4 += v * v * v * v;
    if (i % 2 == 0 && i + 1 < n) pair_corr += v * fast[static_cast<size_t>(i + 1)];
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, kurt = s4 / n;
  CHECK(std::abs(mean) < 0.01);            // σ/√n ≈ 0.0016
  CHECK(std::abs(var - 1.0) < 0.01);       // ≈ 0.0022
  CHECK(std::abs(kurt - 3.0) < 0.06);      // Gaussian fourth moment
  CHECK(std::abs(pair_corr / (n / 2)) < 0.01);  // the two values of a pair are uncorrelated
  // Consecutive calls continue the stream instead of repeating it.
  std::vector<real> next(4);
  fill_normal_pairs(a, next.data(), 4);
  CHECK(next[0] != fast[0]);
}
