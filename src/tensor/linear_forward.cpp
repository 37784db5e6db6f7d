#include "tensor/linear_forward.hpp"

#include <algorithm>

#include "tensor/gemm.hpp"
#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

void linear_forward(int64_t rows, const real* X, const Tensor& W, const real* bias, real* out) {
  DG_CHECK(W.ndim() == 2, "linear_forward: weight must be (out, in), got ", W.describe());
  const int64_t N = W.dim(0), K = W.dim(1);
  if (rows == 0 || N == 0) return;
  if (const PackedMatrix* P = W.packed(); P && K > 0) {
    gemm_packed(rows, X, K, *P, bias, out, N);
    return;
  }
  if (bias) {
    for (int64_t r = 0; r < rows; ++r) std::copy(bias, bias + N, out + r * N);
  }
  gemm(false, true, rows, N, K, X, W.data(), bias ? 1 : 0, out);
}

DG_NAMESPACE_END
