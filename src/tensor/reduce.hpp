// Sums over one axis or over everything, accumulated in double so that the result does not
// depend on how the work is split between threads.
#pragma once
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// x viewed as (outer, n, inner) -> out (outer, inner) [or (outer, 1, inner) with keepdim].
Tensor sum_axis(const Tensor& x, int axis, bool keepdim);
double sum_all(const Tensor& x);
// x (rows, n) row-major -> out (n,): out[j] = Σ_r x[r][j], each column summed in double in row
// order by one thread (columns split over the team): the same bits at any thread count. A
// bias's gradient; gemm_bf16_kernel::pair_rows() computes the same sums in its pass over x.
void column_sums(const real* x, int64_t rows, int64_t n, real* out);

DG_NAMESPACE_END
