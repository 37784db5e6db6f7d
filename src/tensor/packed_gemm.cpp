#include "tensor/packed_gemm.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "tensor/error.hpp"
#include "tensor/gemm_tile.hpp"

DG_NAMESPACE_BEGIN

using namespace packed_gemm;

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
