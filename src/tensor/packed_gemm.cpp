#include "tensor/packed_gemm.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "tensor/error.hpp"
#include "tensor/gemm_bf16.hpp"
#include "tensor/gemm_tile.hpp"

DG_NAMESPACE_BEGIN

using namespace packed_gemm;

void PackedMatrix::Free::operator()(void* p) const { std::free(p); }

namespace {
template <class T>
T* allocate_panels(size_t alignment, int64_t bytes) {  // bytes: a multiple of alignment, as aligned_alloc wants
  void* p = std::aligned_alloc(alignment, static_cast<size_t>(bytes));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}
}  // namespace

PackedMatrix::PackedMatrix(const real* W, int64_t N, int64_t K, Precision precision)
    : PackedMatrix(W, N, K, K, 1, precision) {}

PackedMatrix::PackedMatrix(const real* W, int64_t N, int64_t K, int64_t sn, int64_t sk, Precision precision)
    : n_(N), k_(K), precision_(effective_precision(precision)) {
  DG_CHECK(N > 0 && K > 0, "PackedMatrix: a (", N, ", ", K, ") weight has nothing to pack");
  if (precision_ == Precision::BF16) {
    panels_ = (N + gemm_bf16_kernel::kPanelCols - 1) / gemm_bf16_kernel::kPanelCols;
    bf16_.reset(allocate_panels<uint16_t>(64, bytes()));
    gemm_bf16_kernel::pack_panels(W, N, K, sn, sk, bf16_.get());
    return;
  }
  panels_ = (N + kPanelCols - 1) / kPanelCols;
  data_.reset(allocate_panels<real>(kVectorBytes, bytes()));
  real* out = data_.get();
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
  if (W.precision() == Precision::BF16) {
    gemm_bf16_kernel::run_blocked(M, W.rows(), W.cols(), A, lda, 1, W.bf16_panels(), bias, false, C, ldc);
    return;
  }
  gemm_tile::run_blocked(M, W.rows(), W.cols(), A, lda, 1, &W, nullptr, bias, false, C, ldc);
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
