#include "autograd/ops_fused.hpp"

#include "tensor/fused.hpp"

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
