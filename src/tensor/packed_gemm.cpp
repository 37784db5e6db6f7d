#include "tensor/packed_gemm.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "tensor/error.hpp"
#include "tensor/gemm_tile.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

using namespace packed_gemm;
using gemm_tile::kTiles;
using gemm_tile::Vec;

void PackedMatrix::Free::operator()(real* p) const { std::free(p); }

PackedMatrix::PackedMatrix(const real* W, int64_t N, int64_t K)
    : n_(N), k_(K), panels_((N + kPanelCols - 1) / kPanelCols) {
  DG_CHECK(N > 0 && K > 0, "PackedMatrix: a (", N, ", ", K, ") weight has nothing to pack");
  const size_t size = static_cast<size_t>(bytes());  // a multiple of kVectorBytes, as aligned_alloc wants
  data_.reset(static_cast<real*>(std::aligned_alloc(kVectorBytes, size)));
  if (!data_) throw std::bad_alloc();
  real* out = data_.get();
  for (int64_t p = 0; p < panels_; ++p) {
    const int64_t j0 = p * kPanelCols, nj = std::min<int64_t>(kPanelCols, N - j0);
    real* panel = out + p * K * kPanelCols;  // (K, kPanelCols)
    for (int64_t k = 0; k < K; ++k) {
      real* row = panel + k * kPanelCols;
      for (int64_t j = 0; j < nj; ++j) row[j] = W[(j0 + j) * K + k];
      for (int64_t j = nj; j < kPanelCols; ++j) row[j] = 0;
    }
  }
}

void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc) {
  if (M <= 0) return;
  const int64_t N = W.rows(), K = W.cols(), panels = W.panels();
  // Work items are (row block, panel, row tile), in that order: a thread's consecutive tiles
  // reuse the panel it just brought into cache, and a block of A (kBlockTiles tiles) stays in
  // L2 while the panels pass over it. Batch 1 (89 rows) is a single block.
  constexpr int64_t kBlockTiles = 8;
  const int64_t tiles = (M + kTileRows - 1) / kTileRows;
  const int64_t block_tiles = std::min(tiles, kBlockTiles), blocks = (tiles + block_tiles - 1) / block_tiles;
  const int64_t per_block = panels * block_tiles;
  parallel_for(blocks * per_block, 2 * kTileRows * kPanelCols * K / 64, [&](int64_t w0, int64_t w1) {
    Vec b[2];
    int64_t loaded = -1;
    for (int64_t w = w0; w < w1; ++w) {
      const int64_t blk = w / per_block, p = w % per_block / block_tiles;
      const int64_t t = blk * block_tiles + w % block_tiles;
      if (t >= tiles) continue;  // the last block may be short
      const int64_t j0 = p * kPanelCols, cols = std::min<int64_t>(kPanelCols, N - j0);
      if (p != loaded) {
        alignas(kVectorBytes) real pad[kPanelCols] = {};
        if (bias) std::copy(bias + j0, bias + j0 + cols, pad);
        std::memcpy(b, pad, sizeof pad);
        loaded = p;
      }
      const int64_t r0 = t * kTileRows, rows = std::min<int64_t>(kTileRows, M - r0);
      kTiles[rows - 1](K, A + r0 * lda, lda, 1, W.panel(p), kPanelCols, b, false, C + r0 * ldc + j0, ldc,
                       static_cast<int>(cols));
    }
  });
}

void gemm_packed_ref(int64_t M, const real* A, int64_t lda, const real* W, int64_t N, int64_t K, const real* bias,
                     real* C, int64_t ldc) {
  for (int64_t i = 0; i < M; ++i)
    for (int64_t j = 0; j < N; ++j) {
      double acc = bias ? bias[j] : 0.0;
      for (int64_t k = 0; k < K; ++k) acc += static_cast<double>(A[i * lda + k]) * W[j * K + k];
      C[i * ldc + j] = static_cast<real>(acc);
    }
}

DG_NAMESPACE_END
