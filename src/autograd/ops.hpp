// The differentiable primitives. Each records a Node with an exact backward pass (see var.hpp);
// each has rows in the op table of tests/autograd/test_op_gradients.cpp.
// Shapes in comments: B batch, M frames, C channels.
#pragma once
#include <vector>

#include "autograd/var.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// ---- arithmetic with NumPy broadcasting (ops_arith.cpp) ----
Var add(const Var& a, const Var& b);
Var sub(const Var& a, const Var& b);
Var mul(const Var& a, const Var& b);
Var div(const Var& a, const Var& b);
Var add(const Var& a, real s);
Var mul(const Var& a, real s);
Var neg(const Var& a);
inline Var operator+(const Var& a, const Var& b) { return add(a, b); }
inline Var operator-(const Var& a, const Var& b) { return sub(a, b); }
inline Var operator*(const Var& a, const Var& b) { return mul(a, b); }
inline Var operator/(const Var& a, const Var& b) { return div(a, b); }
inline Var operator+(const Var& a, real s) { return add(a, s); }
inline Var operator-(const Var& a, real s) { return add(a, -s); }
inline Var operator*(const Var& a, real s) { return mul(a, s); }
inline Var operator*(real s, const Var& a) { return mul(a, s); }
inline Var operator/(const Var& a, real s) { return mul(a, real(1) / s); }
inline Var operator-(const Var& a) { return neg(a); }

// ---- products (ops_matmul.cpp) ----
// a (M, K) · b (K, N) -> (M, N); batched: a (..., M, K) · b (..., K, N) with equal leading
// axes, or b 2-D (shared by the batch). ta / tb use the transposed stored operand:
// a stored (..., K, M), b stored (..., N, K).
Var matmul(const Var& a, const Var& b, bool ta = false, bool tb = false);
// PyTorch Linear: x (..., in) · weightᵀ + bias -> (..., out);  weight (out, in), bias (out,) or undefined.
Var linear(const Var& x, const Var& weight, const Var& bias);

// ---- reductions (ops_reduce.cpp) ----
Var sum(const Var& a);                                  // -> scalar ()
Var sum(const Var& a, int axis, bool keepdim = false);
Var mean(const Var& a);
Var mean(const Var& a, int axis, bool keepdim = false);

// ---- layout (ops_shape.cpp) ----
Var reshape(const Var& a, const Shape& shape);          // a view: no copy
Var permute(const Var& a, const std::vector<int>& axes);
Var transpose(const Var& a, int axis0, int axis1);
Var concat(const std::vector<Var>& parts, int axis);
Var narrow(const Var& a, int axis, int64_t start, int64_t length);
// Rows of table (V, C) picked by indices -> (n, C); backward scatter-adds (embedding lookup).
Var gather_rows(const Var& table, const std::vector<int64_t>& indices);

// ---- neural-network primitives (ops_nn.cpp) ----
// Softmax over the last axis of x + mask; mask (a constant) matches x's trailing axes,
// e.g. (M, M) for scores (B, H, M, M). Use −FLT_MAX for disallowed entries.
Var softmax(const Var& x, const Tensor& mask = Tensor());
// x (..., C), weight (C,), bias (C,).
Var layer_norm(const Var& x, const Var& weight, const Var& bias, double eps = 1e-5);
Var gelu(const Var& x);  // erf form
Var silu(const Var& x);
// Inverted dropout: zero with probability p, scale survivors by 1/(1−p); identity when
// !training or p == 0. The mask is a DropoutMask (tensor/dropout_mask.hpp) keyed from `gen`,
// as in the fused ops: independent of the thread count, regenerated in the backward pass.
Var dropout(const Var& x, double p, bool training, Generator& gen);

// ---- losses, mean over all elements (ops_loss.cpp) ----
Var smooth_l1_loss(const Var& pred, const Tensor& target, double beta = 1.0);
Var mse_loss(const Var& pred, const Tensor& target);

DG_NAMESPACE_END
