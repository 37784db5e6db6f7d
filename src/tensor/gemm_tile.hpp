// The register-tile micro-kernel shared by gemm() and gemm_packed(): R rows of C against one
// panel of kPanelCols columns of B, over a depth of K.
//
//   C[r][j] (+)= Σ_k A[r·sr + k·sk] · B[k·ldb + j]      r < R, j < cols ≤ kPanelCols
//
// A is read by scalar broadcasts through two strides, so A and Aᵀ are both "direct"; B is read
// two vectors per k from rows ldb apart: a packed panel (ldb = kPanelCols) or the rows of a
// row-major (K, N) matrix read in place (ldb = N). Accumulators start from `init` (a bias
// panel or zeros, (kPanelCols,), 64-byte aligned) and, when `accumulate`, from the current C.
//
// One variant per instruction set (tensor/cpu_isa.hpp), from the same GCC-vector-extension
// source (gemm_tile.cpp): AVX-512 covers a panel with two vectors in tiles of 12 rows; AVX2
// and SSE cover it in two or four passes of two vectors, 6 rows a tile (their 16 registers).
// Every variant sums each element in the same order, so the AVX-512 and AVX2 variants give
// the same bits (both contract to FMA); a build's generic variant does too if its target has
// FMA, and differs by rounding only where it has none (a portable SSE2 build).
//
// run_blocked() is the loop around it that both products use.
//
// Internal to src/tensor (gemm.cpp, packed_gemm.cpp, gemm_tile.cpp).
#pragma once
#include <array>
#include <cstdint>

#include "tensor/cpu_isa.hpp"
#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN
namespace gemm_tile {

using TileFn = void (*)(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B, int64_t ldb,
                        const real* init, bool accumulate, real* C, int64_t ldc, int cols);

// One variant: tiles of up to `rows` rows; tile[r − 1] computes r rows.
struct Kernel {
  int rows;
  std::array<TileFn, packed_gemm::kMaxTileRows> tile;
};
const Kernel& kernel(Isa isa);

// The blocked, threaded loop over one product (defined in gemm.cpp):
//   C (M, N) = [C +] op(A) · B [+ bias],   op(A)[i][k] = A[i·sr + k·sk],  C rows ldc apart.
// B is `packed` (its panels), or else the row-major (K, N) matrix at `B`, read in place.
// accumulate: add to C's current values; bias: (N,) or nullptr. On the calling thread inside a
// parallel region or for small products, else threads split the panels or the row tiles.
// epilogue(C tile, ldc, rows, cols): applied to each tile of C once its last depth block is in,
// by the thread that computed it (a pointwise function: any split gives the same bits).
using TileEpilogue = void (*)(real* C, int64_t ldc, int64_t rows, int64_t cols);
void run_blocked(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const PackedMatrix* packed,
                 const real* B, const real* bias, bool accumulate, real* C, int64_t ldc, Isa isa,
                 TileEpilogue epilogue = nullptr);

}  // namespace gemm_tile
DG_NAMESPACE_END
