#include "autograd/ops_fused.hpp"

#include "tensor/broadcast.hpp"
#include "tensor/fused.hpp"
#include "tensor/gemm.hpp"

DG_NAMESPACE_BEGIN

Var gelu_dropout(const Var& h, double p, bool training, Generator& gen) {
  const DropoutMask mask = DropoutMask::draw(gen, p, training);
  Tensor vh = h.value();
  Tensor y = Tensor::empty(vh.shape(), "gelu_dropout");  // shaped like h
  gelu_dropout_forward(vh.data(), mask, y.data(), vh.numel());
  return record(y, "gelu_dropout", {&h}, [vh, mask](const BackwardContext& c) {
    Tensor dh = Tensor::empty(vh.shape());
    gelu_dropout_backward(vh.data(), mask, c.grad_output().data(), dh.data(), vh.numel());
    c.add(0, dh);
  });
}

Var gelu_dropout_linear(const Var& h, const Var& weight, const Var& bias, double p, bool training, Generator& gen) {
  const Tensor& H = h.value();
  const Tensor& W = weight.value();
  const int64_t F = H.dim(-1), rows = H.numel() / F, C = W.dim(0);
  DG_CHECK(W.ndim() == 2 && W.dim(1) == F && bias.shape() == Shape{C}, "gelu_dropout_linear: weight ",
           W.describe(), " and bias ", bias.value().describe(), " do not fit input ", H.describe());
  const DropoutMask mask = DropoutMask::draw(gen, p, training);
  std::vector<int64_t> od = H.shape().dims();
  od.back() = C;
  Tensor out = Tensor::empty(Shape(od), "gelu_dropout_linear");  // (rows, C)
  {
    Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F), freed before the backward pass
    gelu_dropout_forward(H.data(), mask, act.data(), rows * F);
    const real* pb = bias.value().data();
    for (int64_t r = 0; r < rows; ++r) std::copy(pb, pb + C, out.data() + r * C);
    gemm(false, true, rows, C, F, act.data(), W.data(), 1, out.data());
  }
  Tensor vh = H, vw = W;
  return record(out, "gelu_dropout_linear", {&h, &weight, &bias}, [=](const BackwardContext& c) {
    const Tensor& g = c.grad_output();  // (rows, C)
    if (c.wants(1)) {
      Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) recomputed
      gelu_dropout_forward(vh.data(), mask, act.data(), rows * F);
      Tensor dw = Tensor::empty(vw.shape());  // (C, F) = gᵀ · act
      gemm(true, false, C, F, rows, g.data(), act.data(), 0, dw.data());
      c.add(1, dw);
    }
    if (c.wants(2)) c.add(2, sum_to_shape(g.reshape(Shape{rows, C}), Shape{C}));
    if (c.wants(0)) {
      Tensor dact = Tensor::empty(Shape{rows, F});  // (rows, F) = g · W
      gemm(false, false, rows, F, C, g.data(), vw.data(), 0, dact.data());
      Tensor dh = Tensor::empty(vh.shape());
      gelu_dropout_backward(vh.data(), mask, dact.data(), dh.data(), rows * F);
      c.add(0, dh);
    }
  });
}

Var add_dropout_layer_norm(const Var& x, const Var& a, const Var& weight, const Var& bias, double p, bool training,
                           Generator& gen, double eps) {
  const Tensor& X = x.value();
  const int64_t C = X.dim(-1), rows = X.numel() / C;
  DG_CHECK(a.shape() == X.shape(), "add_dropout_layer_norm: ", X.describe(), " and ", a.value().describe(),
           " must have one shape");
  DG_CHECK(weight.shape() == Shape{C} && bias.shape() == Shape{C}, "add_dropout_layer_norm: weight ",
           weight.value().describe(), " and bias ", bias.value().describe(), " must be (", C, ",)");
  const DropoutMask mask = DropoutMask::draw(gen, p, training);
  Tensor sum = Tensor::empty(X.shape(), "residual");     // (rows, C) saved
  Tensor y = Tensor::empty(X.shape(), "layer_norm");     // (rows, C)
  Tensor mean = Tensor::empty(Shape{rows}), rstd = Tensor::empty(Shape{rows});  // (rows,)
  add_dropout_layernorm_forward(X.data(), a.value().data(), mask, weight.value().data(), bias.value().data(),
                                sum.data(), y.data(), mean.data(), rstd.data(), rows, C, eps);
  Tensor vw = weight.value();
  return record(y, "add_dropout_layer_norm", {&x, &a, &weight, &bias}, [=](const BackwardContext& c) {
    Tensor dsum = Tensor::empty(sum.shape());
    Tensor da = c.wants(1) ? Tensor::empty(sum.shape()) : Tensor();
    Tensor dw = Tensor::zeros(Shape{C}), db = Tensor::zeros(Shape{C});
    const bool params = c.wants(2) || c.wants(3);
    add_dropout_layernorm_backward(sum.data(), mask, vw.data(), mean.data(), rstd.data(), c.grad_output().data(),
                                   dsum.data(), da.defined() ? da.data() : nullptr, params ? dw.data() : nullptr,
                                   params ? db.data() : nullptr, rows, C);
    if (c.wants(0)) c.add(0, dsum);
    if (c.wants(1)) c.add(1, da);
    if (c.wants(2)) c.add(2, dw);
    if (c.wants(3)) c.add(3, db);
  });
}

DG_NAMESPACE_END
