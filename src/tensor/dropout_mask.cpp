#include "tensor/dropout_mask.hpp"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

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

// The mask is made in chunks of 64 elements, 16 Philox calls, as one 64-bit word of keep bits:
//   bits[c] bit 4·l + j  =  word j of philox4x32(call0 + 16·c + l, key) < threshold
// (element i is word i % 4 of call i / 4), then expanded to scale-or-zero values. The rounds
// are tensor/rng.cpp's philox4x32, lane-parallel; every variant gives the same bits.
namespace {
constexpr int64_t kChunk = 64;         // mask elements per bits word
constexpr int64_t kCallsPerChunk = 16;
constexpr int64_t kBatchChunks = 16;   // chunks made per pass of fill (1024 elements)
constexpr uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;  // Philox4x32's multipliers
constexpr uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;  // and key increments

using KeepBitsFn = void (*)(uint64_t call0, int64_t chunks, uint64_t key, uint32_t threshold, uint64_t* bits);
using ExpandFn = void (*)(uint64_t bits, real scale, real* out);  // out[k] = bit k ? scale : 0, k < 64

// ---- generic: the build's own target --------------------------------------------------------
// Eight 64-bit lanes holding 32-bit Philox words (GCC/Clang vector extensions, so it compiles
// everywhere and vectorises where the build's target allows).
typedef uint64_t u64x8 __attribute__((vector_size(64)));

void keep_bits_generic(uint64_t call0, int64_t chunks, uint64_t key, uint32_t threshold, uint64_t* bits) {
  constexpr uint64_t kLow = 0xFFFFFFFFu;
  for (int64_t c = 0; c < chunks; ++c) {
    uint64_t word = 0;
    for (int half = 0; half < 2; ++half) {
      u64x8 c0, c1, c2 = {}, c3 = {};
      for (int l = 0; l < 8; ++l) {
        const uint64_t ctr = call0 + static_cast<uint64_t>(c * kCallsPerChunk + half * 8 + l);
        c0[l] = ctr & kLow;
        c1[l] = ctr >> 32;
      }
      uint32_t k0 = static_cast<uint32_t>(key), k1 = static_cast<uint32_t>(key >> 32);
      for (int round = 0; round < 10; ++round) {
        const u64x8 p0 = c0 * uint64_t{kM0}, p1 = c2 * uint64_t{kM1};
        const u64x8 n0 = (p1 >> 32) ^ c1 ^ static_cast<uint64_t>(k0);
        const u64x8 n2 = (p0 >> 32) ^ c3 ^ static_cast<uint64_t>(k1);
        c1 = p1 & kLow;
        c3 = p0 & kLow;
        c0 = n0;
        c2 = n2;
        k0 += kW0;
        k1 += kW1;
      }
      for (int l = 0; l < 8; ++l) {
        const int shift = 4 * (half * 8 + l);
        word |= uint64_t{c0[l] < threshold} << shift | uint64_t{c1[l] < threshold} << (shift + 1) |
                uint64_t{c2[l] < threshold} << (shift + 2) | uint64_t{c3[l] < threshold} << (shift + 3);
      }
    }
    bits[c] = word;
  }
}

void expand_generic(uint64_t bits, real scale, real* out) {
  for (int k = 0; k < kChunk; ++k) out[k] = (bits >> k) & 1 ? scale : real(0);
}

#if defined(__x86_64__)
// ---- AVX-512 (x86-64-v4): eight calls per register, in 64-bit lanes ------------------------
// Philox needs 32×32 → 64-bit products: VPMULUDQ gives them from the low halves of 64-bit lanes
// (a VPMULLQ per lane would be a slower instruction for the same product). Each 64-bit lane holds
// one call's word in its low half; the high half is left as garbage that no multiply reads
// (VPMULUDQ ignores it) and that the compare at the end drops, so a round is two multiplies,
// two shifts and two three-way xors per eight calls.
// GCC 12 warns falsely inside its own AVX-512 shift and multiply intrinsics (their
// _mm512_undefined_epi32() source operand).
#pragma GCC diagnostic ignored "-Wuninitialized"
#define DG_AVX512 DG_TARGET_AVX512
#define DG_AVX2 DG_TARGET_AVX2

// Bit l: call l's word < threshold, unsigned, for the calls 0..7 in `lo` and 8..15 in `hi`
// (their words in the low halves of 64-bit lanes).
DG_AVX512 inline uint64_t below_avx512(__m512i lo, __m512i hi, __m512i threshold) {
  const __m512i low_halves = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  return _mm512_cmplt_epu32_mask(_mm512_permutex2var_epi32(lo, low_halves, hi), threshold);
}

// G chunks of 16 calls (two registers of eight calls each per Philox word) from call0 on.
template <int G>
DG_AVX512 inline void keep_chunks_avx512(uint64_t call0, uint64_t key, uint32_t threshold, uint64_t* bits) {
  constexpr int V = 2 * G;
  const __m512i iota = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512i m0 = _mm512_set1_epi64(kM0), m1 = _mm512_set1_epi64(kM1);
  __m512i c0[V], c1[V], c2[V], c3[V];
  for (int v = 0; v < V; ++v) {
    const __m512i ctr = _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(call0 + 8 * v)), iota);
    c0[v] = ctr;  // the low word (the high half is ignored)
    c1[v] = _mm512_srli_epi64(ctr, 32);
    c2[v] = c3[v] = _mm512_setzero_si512();
  }
  uint32_t k0 = static_cast<uint32_t>(key), k1 = static_cast<uint32_t>(key >> 32);
  for (int round = 0; round < 10; ++round) {
    const __m512i kb0 = _mm512_set1_epi64(k0), kb1 = _mm512_set1_epi64(k1);
    for (int v = 0; v < V; ++v) {
      const __m512i p0 = _mm512_mul_epu32(c0[v], m0), p1 = _mm512_mul_epu32(c2[v], m1);
      c0[v] = _mm512_ternarylogic_epi64(_mm512_srli_epi64(p1, 32), c1[v], kb0, 0x96);  // three-way xor
      c2[v] = _mm512_ternarylogic_epi64(_mm512_srli_epi64(p0, 32), c3[v], kb1, 0x96);
      c1[v] = p1;  // low halves: the products' low words
      c3[v] = p0;
    }
    k0 += kW0;
    k1 += kW1;
  }
  const __m512i t = _mm512_set1_epi32(static_cast<int>(threshold));
  for (int g = 0; g < G; ++g) {
    const int a = 2 * g, b = 2 * g + 1;
    // Lane l's compare of word j is element 4·l + j: each 16-bit mask is deposited at stride 4.
    bits[g] = _pdep_u64(below_avx512(c0[a], c0[b], t), 0x1111111111111111ull) |
              _pdep_u64(below_avx512(c1[a], c1[b], t), 0x2222222222222222ull) |
              _pdep_u64(below_avx512(c2[a], c2[b], t), 0x4444444444444444ull) |
              _pdep_u64(below_avx512(c3[a], c3[b], t), 0x8888888888888888ull);
  }
}

DG_AVX512 void keep_bits_avx512(uint64_t call0, int64_t chunks, uint64_t key, uint32_t threshold, uint64_t* bits) {
  int64_t c = 0;
  // Two chunks in flight: 16 registers of state (four at a time were slower: spills).
  for (; c + 2 <= chunks; c += 2) keep_chunks_avx512<2>(call0 + c * kCallsPerChunk, key, threshold, bits + c);
  for (; c < chunks; ++c) keep_chunks_avx512<1>(call0 + c * kCallsPerChunk, key, threshold, bits + c);
}

// ---- AVX2 (x86-64-v3): eight 32-bit lanes, four registers of calls in flight -----------------
DG_AVX2 inline void mul_hi_lo_avx2(__m256i c, __m256i m, __m256i& hi, __m256i& lo) {
  const __m256i even = _mm256_mul_epu32(c, m), odd = _mm256_mul_epu32(_mm256_srli_epi64(c, 32), m);
  hi = _mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA);
  lo = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
}

// Bit l of an 8-bit mask to bit 4·l (PDEP is slow on the AVX2-only Zen 1 and 2).
inline uint32_t spread4(uint32_t x) {
  x = (x | (x << 12)) & 0x000F000Fu;
  x = (x | (x << 6)) & 0x03030303u;
  return (x | (x << 3)) & 0x11111111u;
}

// Bit l: lane l's word < threshold, unsigned, as a signed compare of both with the sign bit
// flipped (t_flipped = threshold ^ 0x80000000).
DG_AVX2 inline uint32_t below_avx2(__m256i w, __m256i t_flipped) {
  const __m256i sign = _mm256_set1_epi32(static_cast<int>(0x80000000u));
  const __m256i lt = _mm256_cmpgt_epi32(t_flipped, _mm256_xor_si256(w, sign));
  return static_cast<uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(lt)));
}

// 2·H half-chunks of 8 calls (H chunks) from call0 on.
template <int H>
DG_AVX2 inline void keep_chunks_avx2(uint64_t call0, uint64_t key, uint32_t threshold, uint64_t* bits) {
  constexpr int G = 2 * H;
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i m0 = _mm256_set1_epi32(static_cast<int>(kM0)), m1 = _mm256_set1_epi32(static_cast<int>(kM1));
  const __m256i sign = _mm256_set1_epi32(static_cast<int>(0x80000000u));
  __m256i c0[G], c1[G], c2[G], c3[G];
  for (int g = 0; g < G; ++g) {
    const uint64_t base = call0 + static_cast<uint64_t>(g * 8);
    const __m256i lo = _mm256_set1_epi32(static_cast<int>(static_cast<uint32_t>(base)));
    const __m256i hi = _mm256_set1_epi32(static_cast<int>(static_cast<uint32_t>(base >> 32)));
    c0[g] = _mm256_add_epi32(lo, iota);
    // The low word wrapped (unsigned c0 < lo): add the carry (a compare's −1 subtracted).
    const __m256i carry = _mm256_cmpgt_epi32(_mm256_xor_si256(lo, sign), _mm256_xor_si256(c0[g], sign));
    c1[g] = _mm256_sub_epi32(hi, carry);
    c2[g] = c3[g] = _mm256_setzero_si256();
  }
  uint32_t k0 = static_cast<uint32_t>(key), k1 = static_cast<uint32_t>(key >> 32);
  for (int round = 0; round < 10; ++round) {
    const __m256i kb0 = _mm256_set1_epi32(static_cast<int>(k0)), kb1 = _mm256_set1_epi32(static_cast<int>(k1));
    for (int g = 0; g < G; ++g) {
      __m256i hi0, lo0, hi1, lo1;
      mul_hi_lo_avx2(c0[g], m0, hi0, lo0);
      mul_hi_lo_avx2(c2[g], m1, hi1, lo1);
      c0[g] = _mm256_xor_si256(_mm256_xor_si256(hi1, c1[g]), kb0);
      c2[g] = _mm256_xor_si256(_mm256_xor_si256(hi0, c3[g]), kb1);
      c1[g] = lo1;
      c3[g] = lo0;
    }
    k0 += kW0;
    k1 += kW1;
  }
  const __m256i t = _mm256_xor_si256(_mm256_set1_epi32(static_cast<int>(threshold)), sign);
  for (int h = 0; h < H; ++h) {
    uint64_t word = 0;
    for (int q = 0; q < 2; ++q) {
      const int g = 2 * h + q;
      const uint32_t b = spread4(below_avx2(c0[g], t)) | spread4(below_avx2(c1[g], t)) << 1 |
                         spread4(below_avx2(c2[g], t)) << 2 | spread4(below_avx2(c3[g], t)) << 3;
      word |= uint64_t{b} << (32 * q);
    }
    bits[h] = word;
  }
}

DG_AVX2 void keep_bits_avx2(uint64_t call0, int64_t chunks, uint64_t key, uint32_t threshold, uint64_t* bits) {
  int64_t c = 0;
  for (; c + 2 <= chunks; c += 2) keep_chunks_avx2<2>(call0 + c * kCallsPerChunk, key, threshold, bits + c);
  for (; c < chunks; ++c) keep_chunks_avx2<1>(call0 + c * kCallsPerChunk, key, threshold, bits + c);
}

#ifndef DG_REAL_DOUBLE
DG_AVX512 void expand_avx512(uint64_t bits, real scale, real* out) {
  const __m512 s = _mm512_set1_ps(scale);
  for (int q = 0; q < 4; ++q)
    _mm512_storeu_ps(out + 16 * q, _mm512_maskz_mov_ps(static_cast<__mmask16>(bits >> (16 * q)), s));
}

DG_AVX2 void expand_avx2(uint64_t bits, real scale, real* out) {
  const __m256 s = _mm256_set1_ps(scale);
  const __m256i lane = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  for (int q = 0; q < 8; ++q) {
    const __m256i b = _mm256_set1_epi32(static_cast<int>((bits >> (8 * q)) & 0xFF));
    const __m256i on = _mm256_cmpeq_epi32(_mm256_and_si256(b, lane), lane);
    _mm256_storeu_ps(out + 8 * q, _mm256_and_ps(_mm256_castsi256_ps(on), s));
  }
}
#else
constexpr ExpandFn expand_avx512 = expand_generic, expand_avx2 = expand_generic;  // float64: tests only
#endif
#endif  // __x86_64__

struct Kernels {
  KeepBitsFn keep_bits;
  ExpandFn expand;
};

Kernels kernels(Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::AVX512) return {keep_bits_avx512, expand_avx512};
  if (isa == Isa::AVX2) return {keep_bits_avx2, expand_avx2};
#endif
  return {keep_bits_generic, expand_generic};
}
}  // namespace

void DropoutMask::fill(int64_t begin, int64_t n, real* out) const { fill(begin, n, out, active_isa()); }

void DropoutMask::fill(int64_t begin, int64_t n, real* out, Isa isa) const {
  if (!active) {
    for (int64_t k = 0; k < n; ++k) out[k] = 1;
    return;
  }
  DG_CHECK(isa_available(isa), "dropout mask: this CPU cannot run the ", isa_name(isa), " kernel");
  const Kernels k = kernels(isa);
  begin += first;  // whole-batch indices: out[i] is element begin + i
  const int64_t end = begin + n, last_chunk = (end + kChunk - 1) / kChunk;
  uint64_t bits[kBatchChunks];
  for (int64_t c0 = begin / kChunk; c0 < last_chunk; c0 += kBatchChunks) {
    const int64_t chunks = std::min(kBatchChunks, last_chunk - c0);
    k.keep_bits(static_cast<uint64_t>(c0 * kCallsPerChunk), chunks, key, threshold, bits);
    for (int64_t c = 0; c < chunks; ++c) {
      const int64_t base = (c0 + c) * kChunk, lo = std::max(begin, base), hi = std::min(end, base + kChunk);
      if (hi - lo == kChunk) {
        k.expand(bits[c], scale, out + (base - begin));
        continue;
      }
      for (int64_t e = lo; e < hi; ++e) out[e - begin] = (bits[c] >> (e - base)) & 1 ? scale : real(0);
    }
  }
}

DG_NAMESPACE_END
