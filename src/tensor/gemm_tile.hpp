// The register-tile micro-kernel shared by gemm() and gemm_packed(): R rows of C against one
// panel of kPanelCols columns of B, over a depth of K.
//
//   C[r][j] (+)= Σ_k A[r·sr + k·sk] · B[k·ldb + j]      r < R, j < cols ≤ kPanelCols
//
// A is read by scalar broadcasts through two strides, so A and Aᵀ are both "direct"; B is read
// two vectors per k from rows ldb apart: a packed panel (ldb = kPanelCols) or the rows of a
// row-major (K, N) matrix read in place (ldb = N). Accumulators start from `init` (a bias
// panel or zeros) and, when `accumulate`, from the current C.
//
// run_blocked() is the loop around it that both products use.
//
// Internal to src/tensor (gemm.cpp, packed_gemm.cpp).
#pragma once
#include <array>
#include <cstdint>
#include <cstring>
#include <utility>

#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN
namespace gemm_tile {

using namespace packed_gemm;
using Vec = real __attribute__((vector_size(kVectorBytes)));                           // aligned
using VecU = real __attribute__((vector_size(kVectorBytes), aligned(alignof(real))));  // any address

template <int R>
void tile(int64_t K, const real* A, int64_t sr, int64_t sk, const real* B, int64_t ldb, const Vec* init,
          bool accumulate, real* C, int64_t ldc, int cols) {
  Vec lo[R], hi[R];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    lo[r] = init[0];
    hi[r] = init[1];
  }
  if (accumulate && cols == kPanelCols) {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      lo[r] += *reinterpret_cast<const VecU*>(C + r * ldc);
      hi[r] += *reinterpret_cast<const VecU*>(C + r * ldc + kLanes);
    }
  } else if (accumulate) {  // a partial panel: never read past the row's last column
    for (int r = 0; r < R; ++r) {
      alignas(kVectorBytes) real c[kPanelCols] = {};
      std::memcpy(c, C + r * ldc, sizeof(real) * cols);
      lo[r] += *reinterpret_cast<const Vec*>(c);
      hi[r] += *reinterpret_cast<const Vec*>(c + kLanes);
    }
  }
  for (int64_t k = 0; k < K; ++k) {
    const real* b = B + k * ldb;
    const Vec p0 = *reinterpret_cast<const VecU*>(b), p1 = *reinterpret_cast<const VecU*>(b + kLanes);
    const real* a = A + k * sk;
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const real x = a[r * sr];
      lo[r] += x * p0;
      hi[r] += x * p1;
    }
  }
  if (cols == kPanelCols) {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      *reinterpret_cast<VecU*>(C + r * ldc) = lo[r];
      *reinterpret_cast<VecU*>(C + r * ldc + kLanes) = hi[r];
    }
  } else {
    for (int r = 0; r < R; ++r) {
      alignas(kVectorBytes) real out[kPanelCols];
      std::memcpy(out, &lo[r], sizeof(Vec));
      std::memcpy(out + kLanes, &hi[r], sizeof(Vec));
      std::memcpy(C + r * ldc, out, sizeof(real) * cols);
    }
  }
}

using TileFn = void (*)(int64_t, const real*, int64_t, int64_t, const real*, int64_t, const Vec*, bool, real*,
                        int64_t, int);

template <int... R>
constexpr std::array<TileFn, sizeof...(R)> make_tiles(std::integer_sequence<int, R...>) {
  return {&tile<R + 1>...};
}
// kTiles[r − 1] handles r rows (the last tile of a product whose M is not a multiple).
inline constexpr auto kTiles = make_tiles(std::make_integer_sequence<int, kTileRows>{});

// The blocked, threaded loop over one product (defined in gemm.cpp):
//   C (M, N) = [C +] op(A) · B [+ bias],   op(A)[i][k] = A[i·sr + k·sk],  C rows ldc apart.
// B is `packed` (its panels), or else the row-major (K, N) matrix at `B`, read in place.
// accumulate: add to C's current values; bias: (N,) or nullptr. On the calling thread inside a
// parallel region or for small products, else threads split the panels or the row tiles.
void run_blocked(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const PackedMatrix* packed,
                 const real* B, const real* bias, bool accumulate, real* C, int64_t ldc);

}  // namespace gemm_tile
DG_NAMESPACE_END
