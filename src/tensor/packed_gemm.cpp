#include "tensor/packed_gemm.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "tensor/activations.hpp"
#include "tensor/block_cache.hpp"
#include "tensor/error.hpp"
#include "tensor/gemm_bf16.hpp"
#include "tensor/gemm_tile.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

using namespace packed_gemm;

namespace {
constexpr int64_t kCachedFrom = 64 << 10;  // bytes; the block cache's granule
}

PanelBuffer::PanelBuffer(int64_t bytes) : bytes_((bytes + 63) / 64 * 64) {  // aligned_alloc wants a multiple
  if (bytes_ == 0) return;
  if (bytes_ >= kCachedFrom) {
    p_ = block_cache::allocate(static_cast<size_t>(bytes_));  // page-aligned
    return;
  }
  p_ = std::aligned_alloc(64, static_cast<size_t>(bytes_));
  if (!p_) throw std::bad_alloc();
}

PanelBuffer::~PanelBuffer() {
  if (!p_) return;
  if (bytes_ >= kCachedFrom) block_cache::release(p_, static_cast<size_t>(bytes_));
  else std::free(p_);
}

PanelBuffer& PanelBuffer::operator=(PanelBuffer&& o) noexcept {
  if (this != &o) {
    this->~PanelBuffer();
    p_ = o.p_, bytes_ = o.bytes_;
    o.p_ = nullptr, o.bytes_ = 0;
  }
  return *this;
}

PackedMatrix::PackedMatrix(const real* W, int64_t N, int64_t K, Precision precision)
    : PackedMatrix(W, N, K, K, 1, precision) {}

PackedMatrix::PackedMatrix(const real* W, int64_t N, int64_t K, int64_t sn, int64_t sk, Precision precision)
    : n_(N), k_(K), precision_(effective_precision(precision)) {
  DG_CHECK(N > 0 && K > 0, "PackedMatrix: a (", N, ", ", K, ") weight has nothing to pack");
  if (precision_ == Precision::BF16) {
    panels_ = (N + gemm_bf16_kernel::kPanelCols - 1) / gemm_bf16_kernel::kPanelCols;
    data_ = PanelBuffer(bytes());
    gemm_bf16_kernel::pack_panels(W, N, K, sn, sk, data_.as<uint16_t>());
    return;
  }
  panels_ = (N + kPanelCols - 1) / kPanelCols;
  data_ = PanelBuffer(bytes());
  real* out = data_.as<real>();
  for (int64_t p = 0; p < panels_; ++p) {
    const int64_t j0 = p * kPanelCols, nj = std::min<int64_t>(kPanelCols, N - j0);
    real* panel = out + p * K * kPanelCols;  // (K, kPanelCols)
    for (int64_t k = 0; k < K; ++k) {
      real* row = panel + k * kPanelCols;
      for (int64_t j = 0; j < nj; ++j) row[j] = W[(j0 + j) * sn + k * sk];
      for (int64_t j = nj; j < kPanelCols; ++j) row[j] = 0;
    }
  }
}

int64_t PackedMatrix::bytes() const {
  if (precision_ == Precision::BF16)
    return panels_ * ((k_ + 1) / 2) * 2 * gemm_bf16_kernel::kPanelCols * static_cast<int64_t>(sizeof(uint16_t));
  return panels_ * k_ * kPanelCols * static_cast<int64_t>(sizeof(real));
}

void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc) {
  gemm_packed(M, A, lda, W, bias, C, ldc, active_isa());
}

void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc, Isa isa) {
  gemm_packed(M, A, lda, W, bias, C, ldc, PackedEpilogue::None, isa);
}

void gemm_packed(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, const real* bias, real* C,
                 int64_t ldc, PackedEpilogue epilogue, Isa isa) {
  if (W.precision() == Precision::BF16) {
    gemm_bf16_kernel::run_blocked(M, W.rows(), W.cols(), A, lda, 1, W.bf16_panels(), bias, false, C, ldc);
    if (epilogue == PackedEpilogue::Gelu)  // the bf16 loop has no epilogue: a pass over C
      parallel_for(M, 40 * W.rows(), [&](int64_t r0, int64_t r1) {
        gelu_rows_inplace(C + r0 * ldc, ldc, r1 - r0, W.rows());
      });
    return;
  }
  const gemm_tile::TileEpilogue tile_epilogue = epilogue == PackedEpilogue::Gelu ? &gelu_rows_inplace : nullptr;
  gemm_tile::run_blocked(M, W.rows(), W.cols(), A, lda, 1, &W, nullptr, bias, false, C, ldc, isa, tile_epilogue);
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
