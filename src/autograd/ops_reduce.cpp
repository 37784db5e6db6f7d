#include "autograd/ops.hpp"
#include "tensor/broadcast.hpp"
#include "tensor/reduce.hpp"

DG_NAMESPACE_BEGIN

Var sum(const Var& a) {
  const Shape sa = a.shape();
  Tensor out = Tensor::scalar(static_cast<real>(sum_all(a.value())), a.name() + ".sum");
  return record(out, "sum", {&a}, [sa](const BackwardContext& c) {
    c.add(0, Tensor::full(sa, c.grad_output().item()));
  });
}

Var sum(const Var& a, int axis, bool keepdim) {
  const Shape sa = a.shape();
  const int ax = sa.normalize_axis(axis);
  Tensor out = sum_axis(a.value(), ax, keepdim);
  return record(out, "sum_axis", {&a}, [sa, ax](const BackwardContext& c) {
    std::vector<int64_t> kd = sa.dims();
    kd[ax] = 1;
    c.add(0, broadcast_to(c.grad_output().reshape(Shape(kd)), sa));
  });
}

Var mean(const Var& a) { return mul(sum(a), real(1) / static_cast<real>(a.numel())); }

Var mean(const Var& a, int axis, bool keepdim) {
  const int64_t n = a.shape()[axis];
  return mul(sum(a, axis, keepdim), real(1) / static_cast<real>(n));
}

DG_NAMESPACE_END
