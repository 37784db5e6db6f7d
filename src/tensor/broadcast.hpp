// Broadcasting elementwise arithmetic and its one inverse, sum_to_shape.
//
// Every broadcast gradient in the engine is reduced by sum_to_shape(): there is exactly one
// place where "which axes were stretched" is decided.
#pragma once
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

enum class BinaryOp { Add, Sub, Mul, Div };

// out = a (op) b with NumPy broadcasting; out has shape broadcast_shapes(a, b).
Tensor binary(BinaryOp op, const Tensor& a, const Tensor& b);
// The naive reference: one index computation per element, no fast paths.
Tensor binary_ref(BinaryOp op, const Tensor& a, const Tensor& b);

// out = a (op) s for a scalar s.
Tensor binary_scalar(BinaryOp op, const Tensor& a, real s);

// Sums `g` over the axes along which a tensor of `shape` was broadcast to g.shape().
// g.shape() must be a broadcast of `shape`. Accumulates in double.
Tensor sum_to_shape(const Tensor& g, const Shape& shape);

// Expands t to `shape` (a broadcast of t.shape()), copying.
Tensor broadcast_to(const Tensor& t, const Shape& shape);

DG_NAMESPACE_END
