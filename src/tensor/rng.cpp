#include "tensor/rng.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

std::array<uint32_t, 4> philox4x32(uint64_t counter, uint64_t key) {
  constexpr uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  uint32_t c0 = static_cast<uint32_t>(counter), c1 = static_cast<uint32_t>(counter >> 32), c2 = 0, c3 = 0;
  uint32_t k0 = static_cast<uint32_t>(key), k1 = static_cast<uint32_t>(key >> 32);
  for (int round = 0; round < 10; ++round) {
    const uint64_t p0 = static_cast<uint64_t>(kM0) * c0;
    const uint64_t p1 = static_cast<uint64_t>(kM1) * c2;
    const uint32_t n0 = static_cast<uint32_t>(p1 >> 32) ^ c1 ^ k0;
    const uint32_t n2 = static_cast<uint32_t>(p0 >> 32) ^ c3 ^ k1;
    c1 = static_cast<uint32_t>(p1);
    c3 = static_cast<uint32_t>(p0);
    c0 = n0;
    c2 = n2;
    k0 += kW0;
    k1 += kW1;
  }
  return {c0, c1, c2, c3};
}

namespace {
// 53 random bits -> [0, 1).
inline double to_unit(uint32_t hi, uint32_t lo) {
  const uint64_t bits = (static_cast<uint64_t>(hi) << 21) ^ (lo >> 11);
  return static_cast<double>(bits & ((uint64_t{1} << 53) - 1)) * 0x1.0p-53;
}
}  // namespace

void Generator::uniform(real* out, int64_t n) {
  const uint64_t base = take(n), key = seed_;
  parallel_for(n, 20, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const auto r = philox4x32(base + i, key);
      out[i] = static_cast<real>(to_unit(r[0], r[1]));
      if (out[i] >= real(1)) out[i] = std::nextafter(real(1), real(0));  // float rounding
    }
  });
}

// Box-Muller over pairs: counter base + j gives u1, u2 and so both normals 2j and 2j + 1,
//   r = √(−2 ln u1) (double, u1 ∈ (0, 1], so |z| reaches 8.6σ),  z = r · (cos θ, sin θ), θ = 2π u2.
// Blocks of pairs go through Eigen's vectorised log, sin and cos; the angle is computed in
// `real`, which is all the precision the float output keeps. 6× faster than one scalar
// normal per counter, which mattered: 1000-step DDPM draws 100 k normals per step.
namespace {
constexpr int64_t kNormalBlock = 256;  // pairs per vectorised block of Generator::normal
}  // namespace

void Generator::normal(real* out, int64_t n) {
  const int64_t pairs = (n + 1) / 2;
  const uint64_t base = take(pairs), key = seed_;
  constexpr int64_t kBlock = kNormalBlock;
  parallel_for((pairs + kBlock - 1) / kBlock, 60 * kBlock, [&](int64_t b0, int64_t b1) {
    Eigen::Array<double, kBlock, 1> u1, radius;
    Eigen::Array<real, kBlock, 1> angle, sin, cos;
    for (int64_t blk = b0; blk < b1; ++blk) {
      const int64_t j0 = blk * kBlock, m = std::min(kBlock, pairs - j0);
      for (int64_t j = 0; j < m; ++j) {
        const auto r = philox4x32(base + j0 + j, key);
        u1[j] = 1.0 - to_unit(r[0], r[1]);
        angle[j] = static_cast<real>(2.0 * M_PI * to_unit(r[2], r[3]));
      }
      radius.head(m) = (-2.0 * u1.head(m).log()).sqrt();
      sin.head(m) = angle.head(m).sin();
      cos.head(m) = angle.head(m).cos();
      for (int64_t j = 0; j < m; ++j) {
        const int64_t i = 2 * (j0 + j);
        out[i] = static_cast<real>(radius[j] * cos[j]);
        if (i + 1 < n) out[i + 1] = static_cast<real>(radius[j] * sin[j]);
      }
    }
  });
}

void Generator::bernoulli(real* out, int64_t n, double p) {
  DG_CHECK(p >= 0 && p <= 1, "bernoulli probability must be in [0, 1], got ", p);
  const uint64_t base = take(n), key = seed_;
  parallel_for(n, 20, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const auto r = philox4x32(base + i, key);
      out[i] = to_unit(r[0], r[1]) < p ? real(1) : real(0);
    }
  });
}

void Generator::normal_slice(real* out, int64_t begin, int64_t n, int64_t total) {
  DG_CHECK(begin >= 0 && n >= 0 && begin + n <= total, "normal_slice: [", begin, ", ", begin + n,
           ") is not inside ", total, " draws");
  const int64_t pairs = (total + 1) / 2;
  const uint64_t base = take(pairs);
  // Vectorised and scalar sin/cos/log may differ in the last bit, so the slice is drawn in the
  // whole call's blocks: from the block holding its first pair to the end of its last pair's.
  const int64_t p0 = begin / 2, p1 = (begin + n + 1) / 2;  // the pairs [p0, p1) hold the slice
  const int64_t a = p0 / kNormalBlock * kNormalBlock;
  const int64_t b = std::min(pairs, (p1 + kNormalBlock - 1) / kNormalBlock * kNormalBlock);
  Generator blocks(seed_);
  blocks.offset_ = base + static_cast<uint64_t>(a);
  std::vector<real> drawn(static_cast<size_t>(std::min(total, 2 * b) - 2 * a));  // the blocks' normals
  blocks.normal(drawn.data(), static_cast<int64_t>(drawn.size()));
  for (int64_t k = 0; k < n; ++k) out[k] = drawn[static_cast<size_t>(begin - 2 * a + k)];
}

double Generator::next_uniform() {
  const auto r = philox4x32(take(1), seed_);
  return to_unit(r[0], r[1]);
}

uint64_t Generator::next_below(uint64_t n) {
  DG_CHECK(n > 0, "next_below(0)");
  // 64 random bits, rejection to avoid modulo bias.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  for (;;) {
    const auto r = philox4x32(take(1), seed_);
    const uint64_t v = (static_cast<uint64_t>(r[0]) << 32) | r[1];
    if (v < limit) return v % n;
  }
}

DG_NAMESPACE_END
