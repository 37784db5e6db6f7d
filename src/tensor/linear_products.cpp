#include "tensor/linear_products.hpp"

#include <algorithm>

#include "tensor/gemm_bf16.hpp"
#include "tensor/linear_bf16.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/reduce.hpp"

DG_NAMESPACE_BEGIN

void linear_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out, Precision precision) {
  DG_CHECK(W.ndim() == 2, "linear_forward: weight must be (out, in), got ", W.describe());
  const int64_t N = W.dim(0), K = W.dim(1);
  if (rows == 0 || N == 0) return;
  if (K == 0) {  // an empty product: the bias alone
    for (int64_t r = 0; r < rows; ++r) {
      if (bias) std::copy(bias, bias + N, out + r * N);
      else std::fill(out + r * N, out + (r + 1) * N, real(0));
    }
    return;
  }
  if (const PackedMatrix* P = W.packed()) {
    gemm_packed(rows, X, K, *P, bias, out, N);
    return;
  }
  // Unpacked (training): pack for this call only, as any GEMM of x · Wᵀ has to.
  gemm_packed(rows, X, K, PackedMatrix(W.data(), N, K, precision), bias, out, N);
}

void linear_backward(int64_t rows, const real* g, const Tensor& W, const real* X, real* dx, real* dw, real* db,
                     Precision precision) {
  if (linear_bf16_applies(precision, W, rows)) return linear_bf16_backward(rows, g, W, X, dx, dw, db);
  const int64_t N = W.dim(0), K = W.dim(1);
  if (db) column_sums(g, rows, N, db);
  if (dx) gemm_in(precision, false, false, rows, K, N, g, W.data(), 0, dx);  // g (rows, N) · W (N, K)
  if (dw) gemm_in(precision, true, false, N, K, rows, g, X, 0, dw);          // gᵀ (N, rows) · X (rows, K)
}

DG_NAMESPACE_END
