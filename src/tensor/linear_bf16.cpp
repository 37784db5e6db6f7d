#include "tensor/linear_bf16.hpp"

#include "tensor/gemm_bf16.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/reduce.hpp"

DG_NAMESPACE_BEGIN

bool linear_bf16_applies(Precision precision, const Tensor& W, int64_t rows) {
  return effective_precision(precision) == Precision::BF16 && W.ndim() == 2 && !W.packed() && rows > 0 &&
         W.dim(0) > 0 && W.dim(1) > 0;
}

void linear_bf16_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw,
                          real* db) {
  const int64_t N = W.dim(0), K = W.dim(1);
  // W packed for dX's call only; g rounded by dX's loop, and once into gᵀ's pairs for dW, the
  // pass that also sums g's columns for db.
  if (dx) gemm_bf16(false, false, rows, K, N, g, W.data(), 0, dx);  // g (rows, N) · W (N, K)
  if (dw) gemm_bf16_streamed(true, N, K, rows, g, X, dw, db);        // gᵀ (N, rows) · X (rows, K)
  else if (db) column_sums(g, rows, N, db);
}

void linear_bf16_forward_rounded(int64_t rows, const uint16_t* X, int64_t ldx, const Tensor& W, const real* bias,
                                 real* out) {
  const int64_t N = W.dim(0), K = W.dim(1);
  DG_CHECK(ldx % 2 == 0 && ldx >= K, "linear_bf16_forward_rounded: rows of ", ldx, " values do not hold pairs of ", K);
  const PackedMatrix P(W.data(), N, K, Precision::BF16);
  gemm_bf16_kernel::run_blocked_rows_of_pairs(rows, N, K, X, ldx / 2, P.bf16_panels(), bias, out, N);
}

void linear_bf16_weight_grad_rounded(int64_t rows, const real* g, const uint16_t* X, int64_t ldx, const Tensor& W,
                                     real* dw, real* db) {
  const int64_t N = W.dim(0), K = W.dim(1);
  DG_CHECK(ldx >= K, "linear_bf16_weight_grad_rounded: rows of ", ldx, " values are shorter than ", K);
  gemm_bf16_streamed_bits(N, K, rows, g, X, ldx, dw, db);  // gᵀ (N, rows) · X (rows, K)
}

DG_NAMESPACE_END
