#include "tensor/gemm_bf16.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "tensor/error.hpp"
#include "tensor/gemm.hpp"
#include "tensor/gemm_split.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace gemm_bf16_kernel {
#ifndef DG_REAL_DOUBLE
namespace {
// Only the functions marked DG_BF16 use AVX-512 and BF16 instructions: the rest of this file,
// and every inline function of the headers above, compiles for the build's target, so no
// AVX-512 copy of a shared inline function can reach a CPU without it.
#define DG_BF16 __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))

constexpr int64_t kBlockTiles = 8;     // row tiles whose bf16 rows are converted together
constexpr int64_t kDepthBlock = 1024;  // even: A's block stays in L2, a panel's slice in L1/L2

// 16 floats -> their bf16 bits in the low half of 16 lanes (bf16_bits(), vectorised).
DG_BF16 inline __m512i bf16_lanes(__m512 x) {
  const __m512i u = _mm512_castps_si512(x);
  const __m512i lsb = _mm512_and_si512(_mm512_srli_epi32(u, 16), _mm512_set1_epi32(1));
  const __m512i rounded = _mm512_srli_epi32(_mm512_add_epi32(u, _mm512_add_epi32(lsb, _mm512_set1_epi32(0x7fff))), 16);
  const __mmask16 nan = _mm512_cmp_ps_mask(x, x, _CMP_UNORD_Q);
  return _mm512_mask_or_epi32(rounded, nan, _mm512_srli_epi32(u, 16), _mm512_set1_epi32(0x40));
}

DG_BF16 void convert(const float* x, uint16_t* out, int64_t n) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm512_cvtepi32_epi16(bf16_lanes(_mm512_loadu_ps(x + i))));
  if (i < n) {
    const __mmask16 m = static_cast<__mmask16>((1u << (n - i)) - 1);
    _mm512_mask_cvtepi32_storeu_epi16(out + i, m, bf16_lanes(_mm512_maskz_loadu_ps(m, x + i)));
  }
}

inline __mmask16 lanes_mask(int n) { return n >= 16 ? __mmask16(0xffff) : n <= 0 ? __mmask16(0) : __mmask16((1u << n) - 1); }

// R rows of C against one packed panel over `pairs` k-pairs:
//   C[r][j] = [C[r][j] +] [bias[j] +] Σ_kp A[r][2kp]·B[2kp][j] + A[r][2kp+1]·B[2kp+1][j]
// A: the bf16 pair (A[r][2kp], A[r][2kp+1]) is at A + 2·(r·rs + kp·ps) (rows of pairs,
// rs = pairs per row and ps = 1, or pairs of rows, rs = 1 and ps = rows per pair); B: the panel
// slice (pairs, kPanelCols, 2), 64-byte aligned.
template <int R>
DG_BF16 void tile(int64_t pairs, const uint16_t* A, int64_t rs, int64_t ps, const uint16_t* B, const float* bias,
                  bool accumulate, float* C, int64_t ldc, int cols) {
  const __mmask16 m0 = lanes_mask(cols), m1 = lanes_mask(cols - 16);
  const __m512 b0 = bias ? _mm512_maskz_loadu_ps(m0, bias) : _mm512_setzero_ps();
  const __m512 b1 = bias ? _mm512_maskz_loadu_ps(m1, bias + 16) : _mm512_setzero_ps();
  __m512 lo[R], hi[R];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    lo[r] = b0;
    hi[r] = b1;
    if (accumulate) {
      lo[r] = _mm512_add_ps(lo[r], _mm512_maskz_loadu_ps(m0, C + r * ldc));
      hi[r] = _mm512_add_ps(hi[r], _mm512_maskz_loadu_ps(m1, C + r * ldc + 16));
    }
  }
  for (int64_t kp = 0; kp < pairs; ++kp) {
    const __m512bh p0 = (__m512bh)_mm512_load_si512(B + kp * 2 * kPanelCols);
    const __m512bh p1 = (__m512bh)_mm512_load_si512(B + kp * 2 * kPanelCols + kPanelCols);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      int32_t pair;  // A[r][2kp] in the low half, A[r][2kp + 1] in the high half
      std::memcpy(&pair, A + 2 * (r * rs + kp * ps), sizeof pair);
      const __m512bh a = (__m512bh)_mm512_set1_epi32(pair);
      lo[r] = _mm512_dpbf16_ps(lo[r], a, p0);
      hi[r] = _mm512_dpbf16_ps(hi[r], a, p1);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    _mm512_mask_storeu_ps(C + r * ldc, m0, lo[r]);
    _mm512_mask_storeu_ps(C + r * ldc + 16, m1, hi[r]);
  }
}

using TileFn = void (*)(int64_t, const uint16_t*, int64_t, int64_t, const uint16_t*, const float*, bool, float*,
                        int64_t, int);
constexpr TileFn kTiles[kTileRows] = {&tile<1>, &tile<2>, &tile<3>, &tile<4>,  &tile<5>,  &tile<6>,
                                      &tile<7>, &tile<8>, &tile<9>, &tile<10>, &tile<11>, &tile<12>};

// 16 float32 values of a k-row rounded to bf16 in the low halves of 32-bit lanes, the
// masked-off lanes zero.
struct RoundedLanes {
  DG_BF16 __m512i operator()(const float* p, __mmask16 m) const { return bf16_lanes(_mm512_maskz_loadu_ps(m, p)); }
};

// A (K, ·) with rows sk apart, op(A) = Aᵀ: k-rows 2kp and 2kp + 1 of op(A)'s rows [r0, r0 + rows)
// -> pairs of rows, out[2·(kp·os + i) + h] = A[k0 + 2kp + h][r0 + i]; the pair past kk is zero.
DG_BF16 void pairs_of_rows(const float* A, int64_t sk, int64_t r0, int64_t rows, int64_t k0, int64_t kk,
                           uint16_t* out, int64_t os) {
  const RoundedLanes lanes;
  for (int64_t kp = 0; kp < (kk + 1) / 2; ++kp) {
    const float* even = A + (k0 + 2 * kp) * sk + r0;
    const bool has_odd = 2 * kp + 1 < kk;
    for (int64_t i = 0; i < rows; i += 16) {
      const __mmask16 m = lanes_mask(static_cast<int>(rows - i));
      const __m512i lo = lanes(even + i, m);
      const __m512i hi = has_odd ? lanes(even + sk + i, m) : _mm512_setzero_si512();
      _mm512_mask_storeu_epi32(out + 2 * (kp * os + i), m, _mm512_or_si512(lo, _mm512_slli_epi32(hi, 16)));
    }
  }
}

// Lanes 8–15 of x (AVX-512F alone: _mm512_extractf32x8_ps would need AVX512DQ).
DG_BF16 inline __m256 upper_half(__m512 x) {
  return _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x), 1));
}

// pairs_of_rows() of all K rows for op(A)'s rows (A's columns) [r0, r0 + rows), and their sums
// sums[i] = Σ_k A[k][r0 + i], each in double in k order (column_sums() of reduce.hpp, bit for bit).
// Blocks of kBlockPairs pairs, and in each, strips of 64 columns whose sums stay in registers.
DG_BF16 void pairs_of_rows_summing(const float* A, int64_t sk, int64_t r0, int64_t rows, int64_t K, uint16_t* out,
                                   int64_t os, float* sums) {
  constexpr int kVecs = 4;                // 16-lane vectors per strip
  constexpr int64_t kBlockPairs = 64;     // a block's k-rows of the thread's columns stay in L2
  const int64_t strips = (rows + 16 * kVecs - 1) / (16 * kVecs), pairs = (K + 1) / 2;
  std::vector<double> acc(static_cast<size_t>(strips * 16 * kVecs), 0.0);  // (strips · 64,)
  for (int64_t b0 = 0; b0 < pairs; b0 += kBlockPairs) {
    const int64_t b1 = std::min(pairs, b0 + kBlockPairs);
    for (int64_t s = 0; s < strips; ++s) {
      const int64_t c0 = s * 16 * kVecs;
      __mmask16 m[kVecs];
      __m512d lo[kVecs], hi[kVecs];  // the columns' sums, lanes 0–7 and 8–15 of each vector
      for (int v = 0; v < kVecs; ++v) {
        m[v] = lanes_mask(static_cast<int>(rows - c0 - 16 * v));
        lo[v] = _mm512_loadu_pd(acc.data() + c0 + 16 * v);
        hi[v] = _mm512_loadu_pd(acc.data() + c0 + 16 * v + 8);
      }
      for (int64_t kp = b0; kp < b1; ++kp) {
        const float* even = A + 2 * kp * sk + r0 + c0;
        const bool has_odd = 2 * kp + 1 < K;
#pragma GCC unroll 4
        for (int v = 0; v < kVecs; ++v) {
          const __m512 e = _mm512_maskz_loadu_ps(m[v], even + 16 * v);
          const __m512 o = has_odd ? _mm512_maskz_loadu_ps(m[v], even + sk + 16 * v) : _mm512_setzero_ps();
          lo[v] = _mm512_add_pd(lo[v], _mm512_cvtps_pd(_mm512_castps512_ps256(e)));
          hi[v] = _mm512_add_pd(hi[v], _mm512_cvtps_pd(upper_half(e)));
          if (has_odd) {
            lo[v] = _mm512_add_pd(lo[v], _mm512_cvtps_pd(_mm512_castps512_ps256(o)));
            hi[v] = _mm512_add_pd(hi[v], _mm512_cvtps_pd(upper_half(o)));
          }
          _mm512_mask_storeu_epi32(out + 2 * (kp * os + c0 + 16 * v), m[v],
                                   _mm512_or_si512(bf16_lanes(e), _mm512_slli_epi32(bf16_lanes(o), 16)));
        }
      }
      for (int v = 0; v < kVecs; ++v) {
        _mm512_storeu_pd(acc.data() + c0 + 16 * v, lo[v]);
        _mm512_storeu_pd(acc.data() + c0 + 16 * v + 8, hi[v]);
      }
    }
  }
  for (int64_t i = 0; i < rows; ++i) sums[i] = static_cast<float>(acc[i]);
}

// op(A)[i][k] = A[i·sr + k·sk], rows [r0, r0 + rows), depth [k0, k0 + kk) -> bf16 pairs in
// `out`, the odd tail zero; sets the tile's strides (rs, ps) in pairs.
void convert_rows(const float* A, int64_t sr, int64_t sk, int64_t r0, int64_t rows, int64_t k0, int64_t kk,
                  uint16_t* out, int64_t& rs, int64_t& ps) {
  const int64_t pairs = (kk + 1) / 2;
  if (sk == 1) {  // A row-major: rows of pairs
    for (int64_t i = 0; i < rows; ++i) {
      convert(A + (r0 + i) * sr + k0, out + i * 2 * pairs, kk);
      if (kk % 2) out[i * 2 * pairs + kk] = 0;
    }
    rs = pairs, ps = 1;
  } else if (sr == 1) {  // Aᵀ stored (K, M): pairs of rows, converted 16 rows at a time
    pairs_of_rows(A, sk, r0, rows, k0, kk, out, rows);
    rs = 1, ps = rows;
  } else {  // any other strides (not used by the products here): one element at a time
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t k = 0; k < 2 * pairs; ++k)
        out[i * 2 * pairs + k] = k < kk ? bf16_bits(A[(r0 + i) * sr + (k0 + k) * sk]) : 0;
    rs = pairs, ps = 1;
  }
}

// 16 bf16 values of a k-row, given as their bits, in the low halves of 32-bit lanes, the
// masked-off lanes zero (RoundedLanes for values rounded already).
struct Bf16Lanes {
  DG_BF16 __m512i operator()(const uint16_t* p, __mmask16 m) const {
    return _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, p));
  }
};

// Depth [k0, k0 + kk) of the panels [p0, p1) of pack_panels() for W with its k-rows contiguous
// in j (sn == 1), rows sk apart, into out (p1 − p0, ⌈kk/2⌉, kPanelCols, 2): each k-pair slice two
// vectors of (even | odd << 16) pairs; the padding columns and the odd depth's last half come out
// zero. W float32 (Lanes = RoundedLanes: rounded here) or bf16 bits (Bf16Lanes).
template <class T, class Lanes>
DG_BF16 void pack_slice_of_rows(const T* W, int64_t N, int64_t sk, int64_t k0, int64_t kk, int64_t p0, int64_t p1,
                                uint16_t* out) {
  const Lanes lanes;
  const int64_t pairs = (kk + 1) / 2;
  for (int64_t p = p0; p < p1; ++p) {
    const int64_t j0 = p * kPanelCols;
    const int cols = static_cast<int>(std::min<int64_t>(kPanelCols, N - j0));
    for (int64_t kp = 0; kp < pairs; ++kp) {
      const T* even = W + (k0 + 2 * kp) * sk + j0;
      const bool has_odd = 2 * kp + 1 < kk;
      uint16_t* dst = out + ((p - p0) * pairs + kp) * 2 * kPanelCols;  // (kPanelCols, 2), 64-byte aligned
      for (int h = 0; h < 2; ++h) {
        const __mmask16 m = lanes_mask(cols - 16 * h);
        const __m512i lo = lanes(even + 16 * h, m);
        const __m512i hi = has_odd ? lanes(even + sk + 16 * h, m) : _mm512_setzero_si512();
        _mm512_store_si512(dst + 32 * h, _mm512_or_si512(lo, _mm512_slli_epi32(hi, 16)));
      }
    }
  }
}

// 8 rows of 8 uint32 -> their transpose, in place.
DG_BF16 inline void transpose_8x8_epi32(__m256i r[8]) {
  __m256i t[8], u[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm256_unpacklo_epi32(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm256_unpackhi_epi32(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 2; ++i) {
    u[4 * i] = _mm256_unpacklo_epi64(t[4 * i], t[4 * i + 2]);
    u[4 * i + 1] = _mm256_unpackhi_epi64(t[4 * i], t[4 * i + 2]);
    u[4 * i + 2] = _mm256_unpacklo_epi64(t[4 * i + 1], t[4 * i + 3]);
    u[4 * i + 3] = _mm256_unpackhi_epi64(t[4 * i + 1], t[4 * i + 3]);
  }
  for (int i = 0; i < 4; ++i) {
    r[i] = _mm256_permute2x128_si256(u[i], u[i + 4], 0x20);
    r[i + 4] = _mm256_permute2x128_si256(u[i], u[i + 4], 0x31);
  }
}

// Rows [j_begin, j_end) of one panel (j_begin its first column) of W whose rows are contiguous in
// k (W[j·sn + k]) -> the panel (⌈K/2⌉, kPanelCols, 2): 8 rows × 8 pairs at a time, each row's 16
// values rounded in one vector and the 8 × 8 block of pairs transposed in registers; an odd K's
// last half zero. The panel's columns past j_end are left for the caller.
DG_BF16 void pack_panel_of_rows(const float* W, int64_t sn, int64_t j_begin, int64_t j_end, int64_t K,
                                uint16_t* panel) {
  const int64_t pairs = (K + 1) / 2;
  for (int64_t jg = j_begin; jg < j_end; jg += 8) {
    const int nr = static_cast<int>(std::min<int64_t>(8, j_end - jg));
    const __mmask8 row_mask = static_cast<__mmask8>((1u << nr) - 1);
    for (int64_t kp0 = 0; kp0 < pairs; kp0 += 8) {
      const __mmask16 m = lanes_mask(static_cast<int>(K - 2 * kp0));
      __m256i r[8];
      for (int i = 0; i < 8; ++i)
        r[i] = i < nr ? _mm512_cvtepi32_epi16(bf16_lanes(_mm512_maskz_loadu_ps(m, W + (jg + i) * sn + 2 * kp0)))
                      : _mm256_setzero_si256();  // (8 pairs,) of row jg + i
      transpose_8x8_epi32(r);                    // r[p]: pair kp0 + p of the 8 rows
      const int np = static_cast<int>(std::min<int64_t>(8, pairs - kp0));
      for (int p = 0; p < np; ++p)
        _mm256_mask_storeu_epi32(panel + (kp0 + p) * 2 * kPanelCols + 2 * (jg - j_begin), row_mask, r[p]);
    }
  }
}

// Where the loop reads op(A): float32, op(A)[i][k] = f[i·sr + k·sk], rounded block by block as
// the loop reaches it.
// Or bf16 pairs rounded before the call: pair (i, kp) at pairs + 2·(i·prs + kp·pps).
struct ASource {
  const real* f = nullptr;
  int64_t sr = 0, sk = 0;
  const uint16_t* pairs = nullptr;
  int64_t prs = 0, pps = 0;
};

// Where it reads B: packed panels (PackedMatrix), or B (K, N) row-major with rows ldb apart,
// float32 (f) or bf16 bits, whose panel slices each thread packs for its own panels as the depth
// loop reaches them (no whole-matrix copy; each element packed once when the panels are split
// over the team).
struct BSource {
  const uint16_t* panels = nullptr;
  const real* f = nullptr;
  const uint16_t* bits = nullptr;
  int64_t ldb = 0;
  bool streamed() const { return f || bits; }
};

void run(int64_t M, int64_t N, int64_t K, const ASource& a, const BSource& b, const real* bias, bool accumulate,
         real* C, int64_t ldc) {
  if (M <= 0 || N <= 0 || K <= 0) return;
  const int64_t panel_count = (N + kPanelCols - 1) / kPanelCols, tiles = (M + kTileRows - 1) / kTileRows;
  const int64_t Kp = (K + 1) / 2 * 2;  // the panels' padded depth
  // Split the rows when B is packed already: each row of A is then rounded once.
  const bool rows_first = !b.streamed();
  gemm_split::over_team(panel_count, tiles, static_cast<double>(M) * N * K, [&](int64_t p0, int64_t p1, int64_t t0,
                                                                              int64_t t1) {
    const int64_t depth = std::min(kDepthBlock, Kp);
    // block rows × kkp, every pair written before it is read. Kept per thread and never zeroed:
    // a fresh zero-filled vector here (up to 196 KB) cost 2% of a batch-1 bf16 forward in memset.
    thread_local std::vector<uint16_t> scratch;
    if (!a.pairs) scratch.resize(std::max(scratch.size(), static_cast<size_t>(kBlockTiles * kTileRows * depth)));
    uint16_t* const pairs_bf16 = scratch.data();
    // (p1 − p0, kkp / 2, kPanelCols, 2), 64-byte aligned
    const PanelBuffer b_slice(b.streamed() ? (p1 - p0) * depth * kPanelCols * int64_t(sizeof(uint16_t)) : 0);
    for (int64_t k0 = 0; k0 < K; k0 += kDepthBlock) {
      const int64_t kk = std::min(kDepthBlock, K - k0), kkp = (kk + 1) / 2 * 2;
      if (b.f) pack_slice_of_rows<real, RoundedLanes>(b.f, N, b.ldb, k0, kk, p0, p1, b_slice.as<uint16_t>());
      if (b.bits) pack_slice_of_rows<uint16_t, Bf16Lanes>(b.bits, N, b.ldb, k0, kk, p0, p1, b_slice.as<uint16_t>());
      for (int64_t tb0 = t0; tb0 < t1; tb0 += kBlockTiles) {
        const int64_t tb1 = std::min(t1, tb0 + kBlockTiles);
        const int64_t r0 = tb0 * kTileRows, r1 = std::min(M, tb1 * kTileRows);
        const uint16_t* block = pairs_bf16;  // the block's rows: pair (r, kp) at 2·(r·rs + kp·ps)
        int64_t rs = a.prs, ps = a.pps;
        if (a.pairs) block = a.pairs + 2 * (r0 * rs + k0 / 2 * ps);
        else convert_rows(a.f, a.sr, a.sk, r0, r1 - r0, k0, kk, pairs_bf16, rs, ps);
        for (int64_t p = p0; p < p1; ++p) {
          const int64_t j0 = p * kPanelCols;
          const int cols = static_cast<int>(std::min<int64_t>(kPanelCols, N - j0));
          const uint16_t* bp = b.streamed() ? b_slice.as<uint16_t>() + (p - p0) * kkp * kPanelCols  // (kkp / 2, kPanelCols, 2)
                                           : b.panels + p * Kp * kPanelCols + k0 * kPanelCols;
          const real* bias_p = bias && k0 == 0 ? bias + j0 : nullptr;  // the bias enters once
          for (int64_t t = tb0; t < tb1; ++t) {
            const int64_t rt = t * kTileRows, rows = std::min<int64_t>(kTileRows, M - rt);
            kTiles[rows - 1](kkp / 2, block + 2 * (rt - r0) * rs, rs, ps, bp, bias_p, accumulate || k0 > 0,
                             C + rt * ldc + j0, ldc, cols);
          }
        }
      }
    }
  }, rows_first);
}
}  // namespace

void to_bf16(const real* x, uint16_t* out, int64_t n) { convert(x, out, n); }

void pair_rows(const real* A, int64_t K, int64_t M, uint16_t* out, real* column_sums) {
  if (!column_sums) {  // depth split over the team: each task's pairs are one contiguous block
    constexpr int64_t kPairsPerTask = 16;
    const int64_t pairs = (K + 1) / 2;
    parallel_for((pairs + kPairsPerTask - 1) / kPairsPerTask, kPairsPerTask * 2 * M, [&](int64_t t0, int64_t t1) {
      const int64_t k0 = 2 * kPairsPerTask * t0, k1 = std::min(K, 2 * kPairsPerTask * t1);
      pairs_of_rows(A, M, 0, M, k0, k1 - k0, out + 2 * (k0 / 2) * M, M);
    });
    return;
  }
  // Columns split over the team, 16 at a time, each summed over all of A's rows in order by one
  // thread: reduce.hpp's column_sums(), bit for bit, in the pass that rounds them.
  constexpr int64_t kLanes = 16;
  parallel_for((M + kLanes - 1) / kLanes, kLanes * K, [&](int64_t c0, int64_t c1) {
    const int64_t i0 = kLanes * c0, i1 = std::min(M, kLanes * c1);
    pairs_of_rows_summing(A, M, i0, i1 - i0, K, out + 2 * i0, M, column_sums + i0);
  });
}

void pack_panels(const real* W, int64_t N, int64_t K, int64_t sn, int64_t sk, uint16_t* out) {
  const int64_t pairs = (K + 1) / 2, panel_count = (N + kPanelCols - 1) / kPanelCols;
  auto at = [&](int64_t j, int64_t kp) {  // the pair (W[j][2kp], W[j][2kp + 1]) in its panel
    return out + (j / kPanelCols) * pairs * 2 * kPanelCols + kp * 2 * kPanelCols + 2 * (j % kPanelCols);
  };
  // Panels on the team (each panel is written by one thread: the same bytes at any count).
  parallel_for(panel_count, pairs * 2 * kPanelCols, [&](int64_t p0, int64_t p1) {
    const int64_t j_begin = p0 * kPanelCols, j_end = std::min(N, p1 * kPanelCols);
    if (sn == 1) {  // k-rows contiguous in j (Wᵀ of a row-major weight, B (K, N) row-major)
      pack_slice_of_rows<real, RoundedLanes>(W, N, sk, 0, K, p0, p1, out + p0 * pairs * 2 * kPanelCols);
      return;
    }
    if (sk == 1) {  // rows of W contiguous in k (a weight's own layout, attention's keys)
      for (int64_t p = p0; p < p1; ++p)
        pack_panel_of_rows(W, sn, p * kPanelCols, std::min(N, (p + 1) * kPanelCols), K, at(p * kPanelCols, 0));
    } else {
      for (int64_t j = j_begin; j < j_end; ++j)
        for (int64_t k = 0; k < 2 * pairs; ++k) at(j, k / 2)[k % 2] = k < K ? bf16_bits(W[j * sn + k * sk]) : 0;
    }
    for (int64_t j = j_end; j < p1 * kPanelCols; ++j)  // the last panel's padding columns
      for (int64_t kp = 0; kp < pairs; ++kp) std::memset(at(j, kp), 0, 2 * sizeof(uint16_t));
  });
}

void run_blocked(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const uint16_t* panels,
                 const real* bias, bool accumulate, real* C, int64_t ldc) {
  ASource a;
  a.f = A, a.sr = sr, a.sk = sk;
  BSource b;
  b.panels = panels;
  run(M, N, K, a, b, bias, accumulate, C, ldc);
}

void run_blocked_streamed(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const real* B,
                          int64_t ldb, real* C, int64_t ldc) {
  ASource a;
  a.f = A, a.sr = sr, a.sk = sk;
  BSource b;
  b.f = B, b.ldb = ldb;
  run(M, N, K, a, b, nullptr, false, C, ldc);
}

void run_blocked_streamed_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_pairs, const real* B, int64_t ldb,
                                real* C, int64_t ldc) {
  ASource a;
  a.pairs = a_pairs, a.prs = 1, a.pps = M;
  BSource b;
  b.f = B, b.ldb = ldb;
  run(M, N, K, a, b, nullptr, false, C, ldc);
}

void run_blocked_rows_of_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_rows, int64_t a_row_pairs,
                               const uint16_t* panels, const real* bias, real* C, int64_t ldc) {
  ASource a;
  a.pairs = a_rows, a.prs = a_row_pairs, a.pps = 1;
  BSource b;
  b.panels = panels;
  run(M, N, K, a, b, bias, false, C, ldc);
}

void run_blocked_streamed_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_pairs, const uint16_t* B_bits,
                                int64_t ldb, real* C, int64_t ldc) {
  ASource a;
  a.pairs = a_pairs, a.prs = 1, a.pps = M;
  BSource b;
  b.bits = B_bits, b.ldb = ldb;
  run(M, N, K, a, b, nullptr, false, C, ldc);
}

#else   // real = double: bf16_supported() is false, nothing calls these
void to_bf16(const real*, uint16_t*, int64_t) { DG_FAIL("bf16 conversion is built for float32 only"); }
void pair_rows(const real*, int64_t, int64_t, uint16_t*, real*) { DG_FAIL("bf16 conversion is built for float32 only"); }
void run_blocked_streamed_pairs(int64_t, int64_t, int64_t, const uint16_t*, const real*, int64_t, real*, int64_t) {
  DG_FAIL("the bf16 GEMM is built for float32 only");
}
void run_blocked_streamed_pairs(int64_t, int64_t, int64_t, const uint16_t*, const uint16_t*, int64_t, real*,
                                int64_t) {
  DG_FAIL("the bf16 GEMM is built for float32 only");
}
void run_blocked_rows_of_pairs(int64_t, int64_t, int64_t, const uint16_t*, int64_t, const uint16_t*, const real*,
                               real*, int64_t) {
  DG_FAIL("the bf16 GEMM is built for float32 only");
}
void pack_panels(const real*, int64_t, int64_t, int64_t, int64_t, uint16_t*) {
  DG_FAIL("bf16 packing is built for float32 only");
}
void run_blocked_streamed(int64_t, int64_t, int64_t, const real*, int64_t, int64_t, const real*, int64_t, real*,
                          int64_t) {
  DG_FAIL("the bf16 GEMM is built for float32 only");
}
void run_blocked(int64_t, int64_t, int64_t, const real*, int64_t, int64_t, const uint16_t*, const real*, bool, real*,
                 int64_t) {
  DG_FAIL("the bf16 GEMM is built for float32 only");
}
#endif
}  // namespace gemm_bf16_kernel

void gemm_bf16(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C) {
  DG_CHECK(bf16_supported(), "gemm_bf16: ", precision_fallback_note(Precision::BF16));
  if (M == 0 || N == 0) return;
  if (K == 0 || (beta != real(0) && beta != real(1))) {
    for (int64_t i = 0; i < M * N; ++i) C[i] = beta == real(0) ? real(0) : C[i] * beta;
    if (K == 0) return;
  }
  // op(B)ᵀ (N, K): element (j, k) at B[j·K + k] when tb, at B[k·N + j] otherwise.
  const PackedMatrix packed(B, N, K, tb ? K : 1, tb ? 1 : N, Precision::BF16);
  gemm_bf16_kernel::run_blocked(M, N, K, A, ta ? 1 : K, ta ? M : 1, packed.bf16_panels(), nullptr, beta != real(0), C,
                                N);
}

void gemm_bf16_streamed(bool ta, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real* C,
                        real* a_sums) {
  DG_CHECK(bf16_supported(), "gemm_bf16_streamed: ", precision_fallback_note(Precision::BF16));
  DG_CHECK(ta || !a_sums, "gemm_bf16_streamed: A's column sums come with Aᵀ only");
  if (!ta) return gemm_bf16_kernel::run_blocked_streamed(M, N, K, A, K, 1, B, N, C, N);
  // Aᵀ: its pairs (⌈K/2⌉, M, 2) are rounded once for the whole team, not by each thread for its
  // panels (the loop splits the panels of B), and read in place by the tiles.
  const gemm_bf16_kernel::PanelPairs pairs(A, K, M, a_sums);
  gemm_bf16_kernel::run_blocked_streamed_pairs(M, N, K, pairs.data(), B, N, C, N);
}

void gemm_bf16_streamed_bits(int64_t M, int64_t N, int64_t K, const real* A, const uint16_t* B, int64_t ldb, real* C,
                             real* a_sums) {
  DG_CHECK(bf16_supported(), "gemm_bf16_streamed_bits: ", precision_fallback_note(Precision::BF16));
  const gemm_bf16_kernel::PanelPairs pairs(A, K, M, a_sums);
  gemm_bf16_kernel::run_blocked_streamed_pairs(M, N, K, pairs.data(), B, ldb, C, N);
}

void gemm_in(Precision precision, bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B,
             real beta, real* C) {
  if (effective_precision(precision) == Precision::BF16) gemm_bf16(ta, tb, M, N, K, A, B, beta, C);
  else gemm(ta, tb, M, N, K, A, B, beta, C);
}

void gemm_bf16_ref(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
                   real* C) {
  auto rounded = [](const real* x, int64_t n) {
    std::vector<real> r(x, x + n);
    for (real& v : r) v = round_to_bf16(static_cast<float>(v));
    return r;
  };
  gemm_ref(ta, tb, M, N, K, rounded(A, M * K).data(), rounded(B, K * N).data(), beta, C);
}

DG_NAMESPACE_END
