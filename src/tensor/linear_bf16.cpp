#include "tensor/linear_bf16.hpp"

#include "tensor/gemm_bf16.hpp"
#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

bool linear_bf16_applies(Precision precision, const Tensor& W, int64_t rows) {
  return effective_precision(precision) == Precision::BF16 && W.ndim() == 2 && !W.packed() && rows > 0 &&
         W.dim(0) > 0 && W.dim(1) > 0;
}

void linear_bf16_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out) {
  // X's rows are rounded as the loop reaches them, each by the one thread that owns them.
  gemm_packed(rows, X, W.dim(1), *W.bf16_product_pack(false), bias, out, W.dim(0));
}

void linear_bf16_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw) {
  if (!dx && !dw) return;
  const BF16Rows grad(g, rows, W.dim(0));  // (rows, N), for both products
  if (dx) gemm_bf16_rows(false, grad, *W.bf16_product_pack(true), dx);
  if (dw) gemm_bf16_rows(true, grad, X, W.dim(1), dw);
}

DG_NAMESPACE_END
