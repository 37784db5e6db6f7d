// The bf16 GEMM: bf16 inputs, float32 accumulation through VDPBF16PS (AVX512-BF16), beside the
// float32 kernel of gemm_tile.hpp and with the same blocking and thread split.
//
//   C (M, N) = [C +] bf16(op(A)) (M, K) · bf16(B) (K, N) [+ bias]
//
// VDPBF16PS multiplies pairs of bf16 along k and adds both products to a float32 lane, so B is
// packed k-pair-major (PackedMatrix with Precision::BF16):
//   panel p (⌈K/2⌉, kPanelCols, 2):  [kp][j][0] = B[2kp][p·kPanelCols + j], [kp][j][1] = B[2kp + 1][...]
// zero-padded past N and, for odd K, past K. Rows of A are converted to bf16 (⌈K/2⌉ pairs each)
// block by block as the loop reaches them; one 32-bit broadcast of a row's pair meets the two
// panel vectors. Each C element is summed by one thread in a fixed order (pairs in k order), so
// the result does not depend on the thread count.
//
// The kernel is compiled for AVX512F/BW + AVX512-BF16 by target attributes (gemm_bf16.cpp), so
// the rest of the binary keeps the build's flags; callers check bf16_supported() (bf16.hpp)
// first: PackedMatrix falls back to float32 panels on other CPUs, and gemm_bf16() is an error.
#pragma once
#include <cstdint>

#include "tensor/bf16.hpp"
#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

namespace gemm_bf16_kernel {
inline constexpr int kPanelCols = 32;  // two vectors of 16 float32 lanes
inline constexpr int kTileRows = 12;   // 24 accumulators + 2 panel vectors + 1 broadcast of 32 registers

// The blocked, threaded loop over one product (packed panels as above):
//   C (M, N) = [C +] op(A) · B [+ bias],  op(A)[i][k] = A[i·sr + k·sk],  C rows ldc apart.
// On the calling thread inside a parallel region or for small products.
void run_blocked(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const uint16_t* panels,
                 const real* bias, bool accumulate, real* C, int64_t ldc);

// The same with op(A) and B both float32, neither copied: op(A)[i][k] = A[i·sr + k·sk] rounded
// block by block as run_blocked() does, B (K, N) row-major with rows ldb apart rounded slice by
// slice by each thread for its own panels; C = the product, overwritten.
void run_blocked_streamed(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const real* B,
                          int64_t ldb, real* C, int64_t ldc);

// The same with op(A) given as bf16 pairs rounded before the call, pair (i, kp) = (op(A)[i][2kp],
// op(A)[i][2kp + 1]) at a_pairs + 2·(kp·M + i): pair_rows()'s layout of Aᵀ.
void run_blocked_streamed_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_pairs, const real* B, int64_t ldb,
                                real* C, int64_t ldc);
// The same with B (K, N) given as bf16 bits, rows ldb apart.
void run_blocked_streamed_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_pairs, const uint16_t* B_bits,
                                int64_t ldb, real* C, int64_t ldc);
// run_blocked() with op(A) (M, K) given as bf16 rows: pair (i, kp) at a_rows + 2·(i·a_row_pairs + kp),
// a_row_pairs ≥ ⌈K/2⌉, an odd K's pad value zero; C overwritten.
void run_blocked_rows_of_pairs(int64_t M, int64_t N, int64_t K, const uint16_t* a_rows, int64_t a_row_pairs,
                               const uint16_t* panels, const real* bias, real* C, int64_t ldc);

// x (n,) -> bf16 (n,), round to nearest even, vectorised; equal to bf16_bits() element by element.
void to_bf16(const real* x, uint16_t* out, int64_t n);
// A (K, M) row-major -> the pairs of its rows (⌈K/2⌉, M, 2): out[2·(kp·M + i) + h] =
// bf16(A[2kp + h][i]), the odd K's last half zero. On the team. With column_sums (M,), also
// column_sums[i] = Σ_k A[k][i], equal bit for bit to column_sums() (reduce.hpp): a bias's
// gradient from the weight gradient's pass over g.
void pair_rows(const real* A, int64_t K, int64_t M, uint16_t* out, real* column_sums = nullptr);

// pair_rows() of A (K, M) in a buffer of its own (the block cache's from 1 MiB).
class PanelPairs {
 public:
  PanelPairs(const real* A, int64_t K, int64_t M, real* column_sums = nullptr)
      : buffer_((K + 1) / 2 * M * 2 * int64_t(sizeof(uint16_t))) {
    pair_rows(A, K, M, buffer_.as<uint16_t>(), column_sums);
  }
  const uint16_t* data() const { return buffer_.as<uint16_t>(); }

 private:
  PanelBuffer buffer_;  // (⌈K/2⌉, M, 2)
};
// The (N, K) matrix with element (j, k) at W[j·sn + k·sk] -> its bf16 panels (the layout above),
// (⌈N/kPanelCols⌉, ⌈K/2⌉, kPanelCols, 2), every padding value zero.
void pack_panels(const real* W, int64_t N, int64_t K, int64_t sn, int64_t sk, uint16_t* out);
}  // namespace gemm_bf16_kernel

// The general product in bf16, the float32 gemm()'s interface (gemm.hpp): C (M, N) =
// bf16(op(A)) · bf16(op(B)) + beta·C. Packs op(B) for this call. Needs bf16_supported().
void gemm_bf16(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C);
// Its reference: the naive triple loop in double on the bf16-rounded inputs.
void gemm_bf16_ref(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
                   real* C);
// C (M, N) = op(A) · B, op(A) = A (M, K), or Aᵀ with A (K, M) when ta, B (K, N) row-major, all
// float32 (the weight gradient gᵀ · X of mixed-precision training, whose operands are the
// largest of a step). B is never copied: each thread rounds the slices of its own panels as the
// loop reaches them. A is rounded row block by row block as the loop reaches it, or, for Aᵀ,
// once into its pairs (pair_rows, K · M · 2 bytes for the call) that every thread reads: the
// loop splits B's panels, so each thread would otherwise round all of Aᵀ, and in strided order.
// Equal bit for bit to gemm_bf16() on the same operands. With ta and a_sums (M,), also
// a_sums[i] = Σ_k A[k][i] from that rounding pass (the bias gradient beside dW = gᵀ · X),
// equal bit for bit to column_sums(A, K, M) (reduce.hpp).
void gemm_bf16_streamed(bool ta, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real* C,
                        real* a_sums = nullptr);
// gemm_bf16_streamed(true, …) with B given as bf16 bits (K, N), rows ldb apart: C (M, N) = Aᵀ · B,
// A (K, M) float32, a_sums as there.
void gemm_bf16_streamed_bits(int64_t M, int64_t N, int64_t K, const real* A, const uint16_t* B, int64_t ldb, real* C,
                             real* a_sums = nullptr);
// gemm() in float32, gemm_bf16() in bf16 where the CPU has it (effective_precision()).
void gemm_in(Precision precision, bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B,
             real beta, real* C);

DG_NAMESPACE_END
