#include "tensor/gemm.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <vector>

#include "tensor/error.hpp"
#include "tensor/gemm_split.hpp"
#include "tensor/gemm_tile.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {
using RowMat = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const RowMat>;
using MMap = Eigen::Map<RowMat>;

template <class CExpr, class AExpr, class BExpr>
void assign(CExpr& c, const AExpr& a, const BExpr& b, real beta) {
  if (beta == real(0)) {
    c.noalias() = a * b;
  } else {
    if (beta != real(1)) c *= beta;
    c.noalias() += a * b;
  }
}

// One product on the calling thread or, outside a parallel region, on Eigen's OpenMP team.
void gemm_one(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
              real* C) {
  MMap c(C, M, N);
  if (K == 0) {
    if (beta == real(0)) c.setZero(); else c *= beta;
    return;
  }
  if (!ta && !tb) assign(c, CMap(A, M, K), CMap(B, K, N), beta);
  else if (!ta && tb) assign(c, CMap(A, M, K), CMap(B, N, K).transpose(), beta);
  else if (ta && !tb) assign(c, CMap(A, K, M).transpose(), CMap(B, K, N), beta);
  else assign(c, CMap(A, K, M).transpose(), CMap(B, N, K).transpose(), beta);
}
}  // namespace

// C = op(A) · op(B) + beta·C on the register-tile kernel (gemm_tile.hpp), blocked as GotoBLAS
// does: for each depth block (256 deep for a B read in place; a packed B in one pass), a block
// of kBlockTiles row tiles meets every panel
// of the thread's columns, so a panel's depth block serves all the tiles and the rows' depth
// block (L2-sized) serves all the panels.
//
// The kernel wants op(B) k-major. B (K, N) row-major (the backward products g · W and the
// weight gradients gᵀ · X) is read in place; only its last, partial panel is copied into a
// zero-padded one. Bᵀ from B stored (N, K) — the forward x · Wᵀ — is packed once per call:
// that is the weight, small beside the batch.
//
// Threads split the columns (panels) when there are enough of them, else the row tiles; each
// C element is computed by one thread in a fixed order, so the result does not depend on the
// thread count (gemm_split.hpp). Inside a parallel region the product runs on the calling thread.
void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C) {
  gemm(ta, tb, M, N, K, A, B, beta, C, active_isa());
}

void gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta, real* C,
          Isa isa) {
  DG_CHECK(isa_available(isa), "gemm: this CPU cannot run the ", isa_name(isa), " kernel");
  if (M == 0 || N == 0) return;
  if (K == 0 || (beta != real(0) && beta != real(1))) {
    for (int64_t i = 0; i < M * N; ++i) C[i] = beta == real(0) ? real(0) : C[i] * beta;
    if (K == 0) return;
  }
  std::unique_ptr<PackedMatrix> packed;
  if (tb) packed = std::make_unique<PackedMatrix>(B, N, K);  // Bᵀ k-major
  gemm_tile::run_blocked(M, N, K, A, ta ? 1 : K, ta ? M : 1, packed.get(), B, nullptr, beta != real(0), C, N, isa);
}

namespace gemm_tile {

void run_blocked(int64_t M, int64_t N, int64_t K, const real* A, int64_t sr, int64_t sk, const PackedMatrix* packed,
                 const real* B, const real* bias, bool accumulate, real* C, int64_t ldc, Isa isa,
                 TileEpilogue epilogue) {
  using namespace packed_gemm;
  if (M <= 0 || N <= 0 || K <= 0) return;
  const Kernel& kernel = gemm_tile::kernel(isa);
  const int64_t tile_rows = kernel.rows;
  const int64_t panels = (N + kPanelCols - 1) / kPanelCols, tiles = (M + tile_rows - 1) / tile_rows;
  // Row tile t is rows [t·M/tiles, (t+1)·M/tiles): as many tiles as whole ones would take, the
  // rows shared out evenly (219 = 10·12 + 9·11, not 18·12 + 3), since a short tile has too few
  // accumulators to hide the FMA latency. Each row's sums do not depend on its tile.
  auto tile_start = [&](int64_t t) { return t * M / tiles; };
  // Depth blocks keep a strided B's slice in L1. A packed panel is contiguous and streams well
  // whole, and one pass over the depth saves re-reading C between blocks.
  const int64_t kDepthBlock = packed ? K : 256;
  // Row tiles per block. A packed weight is read from memory once per block: an inference
  // product (a WavLM layer's 4–16 MB weights against 219 rows) is bound by that stream, so the
  // block takes all the rows while they stay within kRowBlockBytes (L2 and part of L3; 10 %
  // faster than 8 tiles at those shapes). A B read in place (depth blocks of 256) keeps 8.
  constexpr int64_t kRowBlockBytes = int64_t(4) << 20;
  const int64_t kBlockTiles =
      packed ? std::max<int64_t>(8, kRowBlockBytes / (tile_rows * kDepthBlock * static_cast<int64_t>(sizeof(real))))
             : 8;
  gemm_split::over_team(panels, tiles, static_cast<double>(M) * N * K, [&](int64_t p0, int64_t p1, int64_t t0,
                                                                         int64_t t1) {
    alignas(64) const real zero[kPanelCols] = {};
    alignas(64) real bias_panel[kPanelCols];  // (kPanelCols,) this panel's bias, zero-padded
    std::vector<real> edge;  // (kDepthBlock, kPanelCols): the partial last panel of an unpacked B
    for (int64_t k0 = 0; k0 < K; k0 += kDepthBlock) {
      const int64_t kk = std::min(kDepthBlock, K - k0);
      const int64_t last_cols = N - (panels - 1) * kPanelCols;
      if (!packed && last_cols < kPanelCols && p1 == panels) {
        edge.assign(static_cast<size_t>(kk * kPanelCols), real(0));
        const int64_t j0 = (panels - 1) * kPanelCols;
        for (int64_t k = 0; k < kk; ++k)
          std::copy(B + (k0 + k) * N + j0, B + (k0 + k) * N + N, edge.data() + k * kPanelCols);
      }
      for (int64_t tb0 = t0; tb0 < t1; tb0 += kBlockTiles) {
        const int64_t tb1 = std::min(t1, tb0 + kBlockTiles);
        for (int64_t p = p0; p < p1; ++p) {
          const int64_t j0 = p * kPanelCols, cols = std::min<int64_t>(kPanelCols, N - j0);
          const real* bp;  // (kk, ·) rows ldb apart
          int64_t ldb;
          if (packed) bp = packed->panel(p) + k0 * kPanelCols, ldb = kPanelCols;
          else if (cols < kPanelCols) bp = edge.data(), ldb = kPanelCols;
          else bp = B + k0 * N + j0, ldb = N;
          const real* init = zero;  // the bias enters with the first depth block
          if (bias && k0 == 0) {
            std::fill(bias_panel + cols, bias_panel + kPanelCols, real(0));
            std::copy(bias + j0, bias + j0 + cols, bias_panel);
            init = bias_panel;
          }
          for (int64_t t = tb0; t < tb1; ++t) {
            const int64_t r0 = tile_start(t), rows = tile_start(t + 1) - r0;
            kernel.tile[rows - 1](kk, A + r0 * sr + k0 * sk, sr, sk, bp, ldb, init, accumulate || k0 > 0,
                             C + r0 * ldc + j0, ldc, static_cast<int>(cols));
            if (epilogue && k0 + kk == K) epilogue(C + r0 * ldc + j0, ldc, rows, cols);
          }
        }
      }
    }
  });
}

}  // namespace gemm_tile

void gemm_ref(bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A, const real* B, real beta,
              real* C) {
  for (int64_t i = 0; i < M; ++i)
    for (int64_t j = 0; j < N; ++j) {
      double acc = 0;
      for (int64_t k = 0; k < K; ++k) {
        const double a = ta ? A[k * M + i] : A[i * K + k];
        const double b = tb ? B[j * K + k] : B[k * N + j];
        acc += a * b;
      }
      C[i * N + j] = static_cast<real>(acc + (beta == real(0) ? 0.0 : beta * C[i * N + j]));
    }
}

void gemm_batched(int64_t batch, bool ta, bool tb, int64_t M, int64_t N, int64_t K, const real* A,
                  int64_t stride_a, const real* B, int64_t stride_b, real beta, real* C, int64_t stride_c) {
  if (batch == 1) {
    gemm(ta, tb, M, N, K, A, B, beta, C);
    return;
  }
  parallel_for(batch, M * N * (K + 1), [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b)
      gemm_one(ta, tb, M, N, K, A + b * stride_a, B + b * stride_b, beta, C + b * stride_c);
  });
}

DG_NAMESPACE_END
