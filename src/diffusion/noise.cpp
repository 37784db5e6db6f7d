#include "diffusion/noise.hpp"

#include <cmath>

#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
// 53 random bits -> [0, 1), as the Generator does.
inline double unit(uint32_t hi, uint32_t lo) {
  const uint64_t bits = (static_cast<uint64_t>(hi) << 21) ^ (lo >> 11);
  return static_cast<double>(bits & ((uint64_t{1} << 53) - 1)) * 0x1.0p-53;
}

// Pair p of the stream: (R cos θ, R sin θ) with R = √(−2 ln u1), θ = 2π u2, u1 ∈ (0, 1].
inline void pair(uint64_t counter, uint64_t key, double* a, double* b) {
  const auto r = philox4x32(counter, key);
  const double radius = std::sqrt(-2.0 * std::log(1.0 - unit(r[0], r[1])));
  const double theta = 2.0 * M_PI * unit(r[2], r[3]);
  *a = radius * std::cos(theta);
  *b = radius * std::sin(theta);
}

uint64_t take_pairs(Generator& gen, int64_t n) {
  const uint64_t base = gen.offset();
  gen.set_state(gen.seed(), base + static_cast<uint64_t>((n + 1) / 2));
  return base;
}
}  // namespace

void fill_normal_pairs(Generator& gen, real* out, int64_t n) {
  const uint64_t key = gen.seed(), base = take_pairs(gen, n);
  const int64_t pairs = (n + 1) / 2;
  parallel_for(pairs, 60, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      double a, b;
      pair(base + static_cast<uint64_t>(p), key, &a, &b);
      out[2 * p] = static_cast<real>(a);
      if (2 * p + 1 < n) out[2 * p + 1] = static_cast<real>(b);
    }
  });
}

void fill_normal_pairs_ref(Generator& gen, real* out, int64_t n) {
  const uint64_t key = gen.seed(), base = take_pairs(gen, n);
  for (int64_t i = 0; i < n; ++i) {
    double a, b;
    pair(base + static_cast<uint64_t>(i / 2), key, &a, &b);
    out[i] = static_cast<real>(i % 2 == 0 ? a : b);
  }
}

DG_NAMESPACE_END
