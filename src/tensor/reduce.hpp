// Sums over one axis or over everything, accumulated in double so that the result does not
// depend on how the work is split between threads.
#pragma once
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// x viewed as (outer, n, inner) -> out (outer, inner) [or (outer, 1, inner) with keepdim].
Tensor sum_axis(const Tensor& x, int axis, bool keepdim);
double sum_all(const Tensor& x);

DG_NAMESPACE_END
