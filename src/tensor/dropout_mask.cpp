#include "tensor/dropout_mask.hpp"

#include <algorithm>
#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

DropoutMask DropoutMask::draw(Generator& gen, double p, bool training, int64_t numel) {
  DG_CHECK(p >= 0 && p < 1, "dropout probability must be in [0, 1), got ", p);
  DropoutMask m;
  if (!training || p == 0) return m;
  m.active = true;
  m.key = (gen.next_below(uint64_t{1} << 32) << 32) | gen.next_below(uint64_t{1} << 32);
  m.threshold = static_cast<uint32_t>(std::llround((1.0 - p) * 4294967296.0 > 4294967295.0 ? 4294967295.0
                                                                                            : (1.0 - p) * 4294967296.0));
  m.scale = static_cast<real>(1.0 / (1.0 - p));
  const Generator::BatchShare share = gen.batch_share();
  if (share.count > 0) {
    DG_CHECK(numel >= 0 && numel % share.count == 0, "dropout: ", numel, " elements do not split into ", share.count, " samples");
    m.first = share.first * (numel / share.count);
  }
  return m;
}

bool DropoutMask::keep(int64_t i) const {
  if (!active) return true;
  const int64_t g = first + i;
  return philox4x32(static_cast<uint64_t>(g) / 4, key)[g % 4] < threshold;
}

namespace {
// Eight 64-bit lanes (one AVX-512 register) holding 32-bit Philox words; GCC/Clang vector
// extensions, so it compiles everywhere and vectorises where the CPU allows.
typedef uint64_t u64x8 __attribute__((vector_size(64)));
constexpr int kLanes = 8;
constexpr int kCallsPerBlock = 2 * kLanes;           // Philox calls per block
constexpr int64_t kBlockElems = 4 * kCallsPerBlock;  // mask elements per block

// words[4·l + j] = philox4x32(first + l, key)[j] for l < kCallsPerBlock: the rounds of
// tensor/rng.cpp's philox4x32, lane-parallel.
void philox_block(uint64_t first, uint64_t key, uint32_t* words) {
  constexpr uint64_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u, kLow = 0xFFFFFFFFu;
  for (int half = 0; half < 2; ++half) {
    u64x8 c0, c1, c2 = {}, c3 = {};
    for (int l = 0; l < kLanes; ++l) {
      const uint64_t ctr = first + static_cast<uint64_t>(half * kLanes + l);
      c0[l] = ctr & kLow;
      c1[l] = ctr >> 32;
    }
    uint32_t k0 = static_cast<uint32_t>(key), k1 = static_cast<uint32_t>(key >> 32);
    for (int round = 0; round < 10; ++round) {
      const u64x8 p0 = c0 * kM0, p1 = c2 * kM1;
      const u64x8 n0 = (p1 >> 32) ^ c1 ^ static_cast<uint64_t>(k0);
      const u64x8 n2 = (p0 >> 32) ^ c3 ^ static_cast<uint64_t>(k1);
      c1 = p1 & kLow;
      c3 = p0 & kLow;
      c0 = n0;
      c2 = n2;
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
    for (int l = 0; l < kLanes; ++l) {
      uint32_t* w = words + 4 * (half * kLanes + l);
      w[0] = static_cast<uint32_t>(c0[l]);
      w[1] = static_cast<uint32_t>(c1[l]);
      w[2] = static_cast<uint32_t>(c2[l]);
      w[3] = static_cast<uint32_t>(c3[l]);
    }
  }
}
}  // namespace

void DropoutMask::fill(int64_t begin, int64_t n, real* out) const {
  if (!active) {
    for (int64_t k = 0; k < n; ++k) out[k] = 1;
    return;
  }
  // Element i is word i % 4 of Philox call i / 4 (whole-batch indices).
  begin += first;  // out[k] is element begin + k
  const int64_t end = begin + n;
  uint32_t words[kBlockElems];
  for (int64_t base = (begin / kBlockElems) * kBlockElems; base < end; base += kBlockElems) {
    philox_block(static_cast<uint64_t>(base / 4), key, words);
    const int64_t lo = std::max(begin, base), hi = std::min(end, base + kBlockElems);
    const uint32_t* w = words + (lo - base);
    real* o = out + (lo - begin);
    const int64_t len = hi - lo;
    const uint32_t t = threshold;
    const real sc = scale;
    for (int64_t k = 0; k < len; ++k) o[k] = w[k] < t ? sc : real(0);
  }
}

DG_NAMESPACE_END
