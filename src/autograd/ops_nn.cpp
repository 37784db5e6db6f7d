#include "autograd/ops.hpp"
#include "tensor/activations.hpp"
#include "tensor/layernorm.hpp"
#include "tensor/softmax.hpp"

DG_NAMESPACE_BEGIN

Var softmax(const Var& x, const Tensor& mask) {
  const Tensor& X = x.value();
  DG_CHECK(X.ndim() >= 1, "softmax of a scalar");
  const int64_t cols = X.dim(-1), rows = cols ? X.numel() / cols : 0;
  int64_t mask_rows = 0;
  if (mask.defined()) {
    const Shape& ms = mask.shape();
    bool fits = ms.ndim() >= 1 && ms.ndim() <= X.ndim();
    for (int i = 1; fits && i <= ms.ndim(); ++i) fits = ms[-i] == X.shape()[-i];
    DG_CHECK(fits, "softmax: mask ", mask.describe(), " must match the trailing axes of ", X.describe());
    mask_rows = mask.numel() / cols;
  }
  Tensor y = Tensor::empty(X.shape(), "softmax");
  softmax_forward(X.data(), mask.defined() ? mask.data() : nullptr, mask_rows, y.data(), rows, cols);
  return record(y, "softmax", {&x}, [y, rows, cols](const BackwardContext& c) {
    Tensor dx = Tensor::empty(y.shape());
    softmax_backward(y.data(), c.grad_output().data(), dx.data(), rows, cols);
    c.add(0, dx);
  });
}

Var layer_norm(const Var& x, const Var& weight, const Var& bias, double eps) {
  const Tensor& X = x.value();
  const int64_t C = X.dim(-1), rows = X.numel() / C;
  DG_CHECK(weight.shape() == Shape{C} && bias.shape() == Shape{C}, "layer_norm: weight ", weight.value().describe(),
           " and bias ", bias.value().describe(), " must be (", C, ",) for input ", X.describe());
  Tensor y = Tensor::empty(X.shape(), "layer_norm");
  Tensor mean = Tensor::empty(Shape{rows}), rstd = Tensor::empty(Shape{rows});
  layernorm_forward(X.data(), weight.value().data(), bias.value().data(), y.data(), mean.data(), rstd.data(), rows,
                    C, eps);
  Tensor vx = X, vw = weight.value();
  return record(y, "layer_norm", {&x, &weight, &bias}, [=](const BackwardContext& c) {
    Tensor dx = Tensor::empty(vx.shape());
    Tensor dw = Tensor::empty(Shape{C}), db = Tensor::empty(Shape{C});
    const bool params = c.wants(1) || c.wants(2);
    layernorm_backward(vx.data(), vw.data(), mean.data(), rstd.data(), c.grad_output().data(), dx.data(),
                       params ? dw.data() : nullptr, params ? db.data() : nullptr, rows, C);
    if (c.wants(0)) c.add(0, dx);
    if (c.wants(1)) c.add(1, dw);
    if (c.wants(2)) c.add(2, db);
  });
}

namespace {
// A pointwise activation from its forward/backward kernel pair; backward needs only x.
using PointwiseForward = void (*)(const real*, real*, int64_t);
using PointwiseBackward = void (*)(const real*, const real*, real*, int64_t);
Var pointwise(const Var& x, const char* op, PointwiseForward forward, PointwiseBackward backward) {
  Tensor vx = x.value();
  Tensor y = Tensor::empty(vx.shape(), op);
  forward(vx.data(), y.data(), vx.numel());
  return record(y, op, {&x}, [vx, backward](const BackwardContext& c) {
    Tensor dx = Tensor::empty(vx.shape());
    backward(vx.data(), c.grad_output().data(), dx.data(), vx.numel());
    c.add(0, dx);
  });
}
}  // namespace

Var gelu(const Var& x) {
  Tensor vx = x.value();
  Tensor y = Tensor::empty(vx.shape(), "gelu");
  gelu_forward(vx.data(), y.data(), vx.numel());
  return record(y, "gelu", {&x}, [vx](const BackwardContext& c) {
    Tensor dx = Tensor::empty(vx.shape());
    gelu_backward(vx.data(), c.grad_output().data(), dx.data(), vx.numel());
    c.add(0, dx);
  });
}
Var silu(const Var& x) { return pointwise(x, "silu", silu_forward, silu_backward); }

Var dropout(const Var& x, double p, bool training, Generator& gen) {
  // The fused kernels' mechanism (tensor/dropout_mask): a key from `gen`, the mask regenerated
  // in the backward pass, so a composed layer and a fused one drop the same elements.
  const DropoutMask mask = DropoutMask::draw(gen, p, training, x.numel());
  if (!mask.active) return x;
  const int64_t n = x.numel();
  Tensor y = Tensor::empty(x.shape(), "dropout");
  mask.fill(0, n, y.data());  // 1/(1−p) or 0
  const real* px = x.value().data();
  for (int64_t i = 0; i < n; ++i) y[i] *= px[i];
  return record(y, "dropout", {&x}, [mask, shape = x.shape(), n](const BackwardContext& c) {
    Tensor dx = Tensor::empty(shape);
    mask.fill(0, n, dx.data());
    const real* g = c.grad_output().data();
    for (int64_t i = 0; i < n; ++i) dx[i] *= g[i];
    c.add(0, dx);
  });
}

DG_NAMESPACE_END
