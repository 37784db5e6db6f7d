#include "autograd/ops.hpp"
#include "tensor/broadcast.hpp"

DG_NAMESPACE_BEGIN

Var add(const Var& a, const Var& b) {
  const Shape sa = a.shape(), sb = b.shape();
  return record(binary(BinaryOp::Add, a.value(), b.value()), "add", {&a, &b}, [sa, sb](const BackwardContext& c) {
    if (c.wants(0)) c.add(0, sum_to_shape(c.grad_output(), sa));
    if (c.wants(1)) c.add(1, sum_to_shape(c.grad_output(), sb));
  });
}

Var sub(const Var& a, const Var& b) {
  const Shape sa = a.shape(), sb = b.shape();
  return record(binary(BinaryOp::Sub, a.value(), b.value()), "sub", {&a, &b}, [sa, sb](const BackwardContext& c) {
    if (c.wants(0)) c.add(0, sum_to_shape(c.grad_output(), sa));
    if (c.wants(1)) c.add(1, sum_to_shape(binary_scalar(BinaryOp::Mul, c.grad_output(), -1), sb));
  });
}

Var mul(const Var& a, const Var& b) {
  Tensor va = a.value(), vb = b.value();
  return record(binary(BinaryOp::Mul, va, vb), "mul", {&a, &b}, [va, vb](const BackwardContext& c) {
    if (c.wants(0)) c.add(0, sum_to_shape(binary(BinaryOp::Mul, c.grad_output(), vb), va.shape()));
    if (c.wants(1)) c.add(1, sum_to_shape(binary(BinaryOp::Mul, c.grad_output(), va), vb.shape()));
  });
}

Var div(const Var& a, const Var& b) {
  Tensor va = a.value(), vb = b.value();
  Tensor out = binary(BinaryOp::Div, va, vb);
  const Shape sa = va.shape();
  return record(out, "div", {&a, &b}, [out, vb, sa](const BackwardContext& c) {
    // d(a/b)/da = 1/b;  d(a/b)/db = −(a/b)/b
    Tensor g_over_b = binary(BinaryOp::Div, c.grad_output(), vb);
    if (c.wants(0)) c.add(0, sum_to_shape(g_over_b, sa));
    if (c.wants(1)) c.add(1, sum_to_shape(binary_scalar(BinaryOp::Mul, binary(BinaryOp::Mul, g_over_b, out), -1), vb.shape()));
  });
}

Var add(const Var& a, real s) {
  return record(binary_scalar(BinaryOp::Add, a.value(), s), "add_scalar", {&a},
                [](const BackwardContext& c) { c.add(0, c.grad_output()); });
}

Var mul(const Var& a, real s) {
  return record(binary_scalar(BinaryOp::Mul, a.value(), s), "mul_scalar", {&a},
                [s](const BackwardContext& c) { c.add(0, binary_scalar(BinaryOp::Mul, c.grad_output(), s)); });
}

Var neg(const Var& a) { return mul(a, real(-1)); }

DG_NAMESPACE_END
