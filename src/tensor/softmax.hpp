// Softmax over the last axis of `rows` rows of `cols` values, with an optional additive mask.
//
// The mask has `mask_rows` rows of `cols` and row r of x uses mask row r % mask_rows, which is
// how an (M, M) mask broadcasts over (B, H, M, M) scores. Masked entries should be −FLT_MAX
// (finite), never −inf: a fully masked row then gives a uniform row instead of NaN.
#pragma once
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

//   x, y: (rows, cols);  mask: (mask_rows, cols) or nullptr
void softmax_forward(const real* x, const real* mask, int64_t mask_rows, real* y, int64_t rows, int64_t cols);
//   dx = y ⊙ (dy − Σ_j dy_j y_j), row by row
void softmax_backward(const real* y, const real* dy, real* dx, int64_t rows, int64_t cols);
void softmax_forward_ref(const real* x, const real* mask, int64_t mask_rows, real* y, int64_t rows, int64_t cols);

DG_NAMESPACE_END
