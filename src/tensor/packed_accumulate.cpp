#include "tensor/packed_accumulate.hpp"

#include "tensor/gemm_bf16.hpp"
#include "tensor/gemm_tile.hpp"

DG_NAMESPACE_BEGIN

void gemm_packed_accumulate(int64_t M, const real* A, int64_t lda, const PackedMatrix& W, real* C, int64_t ldc) {
  if (W.precision() == Precision::BF16) {
    gemm_bf16_kernel::run_blocked(M, W.rows(), W.cols(), A, lda, 1, W.bf16_panels(), nullptr, true, C, ldc);
    return;
  }
  gemm_tile::run_blocked(M, W.rows(), W.cols(), A, lda, 1, &W, nullptr, nullptr, true, C, ldc, active_isa());
}

DG_NAMESPACE_END
