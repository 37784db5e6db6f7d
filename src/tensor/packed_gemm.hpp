// Inference GEMM against a weight packed once: C (M, N) = A (M, K) · Wᵀ + bias.
//
// A Linear layer's weight W is stored (N, K) = (out, in), as PyTorch has it. A general GEMM
// re-packs it into cache-friendly panels on every call; at batch 1 (M = 89 rows) that copy of
// all 9 M weights costs as much as a fifth of the arithmetic. PackedMatrix does it once: W is
// cut into panels of kPanelCols output columns, each stored k-major — panel p holds
// W[p·kPanelCols + j][k] at [k][j], zero-padded past N — so the micro-kernel streams one panel
// with two vector loads per k while it broadcasts a tile of A's rows against it.
//
// The kernel is written with GCC vector extensions, and compiled for AVX-512, AVX2 and the
// build's own target, chosen at run time (tensor/cpu_isa.hpp); gemm_packed_ref() is the naive
// loop beside it.
//
// Packed with Precision::BF16 (on a CPU with AVX512-BF16; elsewhere the pack falls back to
// float32, see precision()), the panels hold bf16 k-pairs for the VDPBF16PS kernel
// (gemm_bf16.hpp) at half the bytes, and gemm_packed() rounds A to bf16 and accumulates in
// float32.
#pragma once
#include <cstdint>
#include <memory>

#include "tensor/bf16.hpp"
#include "tensor/cpu_isa.hpp"

DG_NAMESPACE_BEGIN

namespace packed_gemm {
// The panel layout, the same for every variant of the micro-kernel (gemm_tile.hpp, chosen at run
// time): 128 bytes of columns, two AVX-512 vectors (four AVX2 or eight SSE vectors, in passes).
inline constexpr int kPanelCols = 128 / static_cast<int>(sizeof(real));
inline constexpr int kMaxTileRows = 12;  // the tallest variant's tile (AVX-512: 24 accumulators of 32 registers)
}  // namespace packed_gemm

// A 64-byte aligned buffer of `bytes` for packed or rounded matrices: from the block cache
// (tensor/block_cache.hpp) from 64 KiB on, so the packs that training makes every step reuse
// their blocks instead of page-faulting fresh ones in (or scattering the C heap); from the C
// heap below that.

class PanelBuffer {
 public:
  PanelBuffer() = default;
  explicit PanelBuffer(int64_t bytes);
  ~PanelBuffer();
  PanelBuffer(PanelBuffer&& o) noexcept : p_(o.p_), bytes_(o.bytes_) { o.p_ = nullptr, o.bytes_ = 0; }
  PanelBuffer& operator=(PanelBuffer&& o) noexcept;
  PanelBuffer(const PanelBuffer&) = delete;
  PanelBuffer& operator=(const PanelBuffer&) = delete;
  template <class T>
  T* as() const {
    return static_cast<T*>(p_);
  }

 private:
  void* p_ = nullptr;
  int64_t bytes_ = 0;  // as allocated: a multiple of 64
};

class PackedMatrix {
 public:
  // W (N, K) row-major.
  PackedMatrix(const real* W, int64_t N, int64_t K, Precision precision = Precision::Float32);
  // Element (j, k) of the (N, K) weight at W[j·sn + k·sk]: op(B)ᵀ of a general product.
  PackedMatrix(const real* W, int64_t N, int64_t K, int64_t sn, int64_t sk, Precision precision);
  // What the panels hold: the precision asked for, or Float32 where the CPU lacks BF16.
  Precision precision() const { return precision_; }
  int64_t rows() const { return n_; }  // N, the output width
  int64_t cols() const { return k_; }  // K, the reduction depth
  int64_t panels() const { return panels_; }
  // Float32: panel p: (K, kPanelCols), 64-byte aligned.
  const real* panel(int64_t p) const { return data_.as<real>() + p * k_ * packed_gemm::kPanelCols; }
  // BF16: all panels, (panels, ⌈K/2⌉, gemm_bf16_kernel::kPanelCols, 2), 64-byte aligned.
  const uint16_t* bf16_panels() const { return data_.as<uint16_t>(); }
  int64_t bytes() const;

 private:
  int64_t n_, k_, panels_;
  Precision precision_;
  PanelBuffer data_;  // float32: (panels, K, kPanelCols); bf16: (panels, ⌈K/2⌉, 32, 2)
};

// C (M, N) = A (M, K) · Wᵀ + bias;  A rows are lda apart, C rows ldc apart; bias (N,) or nullptr.
// In W's precision (a bf16 pack rounds A to bf16 and accumulates in float32). Threaded over (panel, row tile) pairs on the team when called outside a parallel region.
void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc);
// The same on one variant of the float32 micro-kernel (tests, dg-bench; a bf16 pack ignores it).
void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc, Isa isa);
// What gemm_packed does to each finished output tile (its rows × up to kPanelCols columns)
// while the tile is in L1, instead of a separate pass over C: Gelu = gelu_forward's exact erf
// GELU after the bias, the same bits as gemm_packed then gelu_forward over C.
enum class PackedEpilogue { None, Gelu };
void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc, PackedEpilogue epilogue, Isa isa = active_isa());
// The same from the unpacked W (N, K), one multiply-add at a time in double.
void gemm_packed_ref(int64_t M, const real* A, int64_t lda, const real* W, int64_t N, int64_t K, const real* bias,
                     real* C, int64_t ldc);

DG_NAMESPACE_END
