#include "autograd/ops_fused.hpp"

#include "tensor/broadcast.hpp"
#include "tensor/fused.hpp"
#include "tensor/gemm.hpp"
#include "tensor/linear_forward.hpp"

DG_NAMESPACE_BEGIN

Var linear_dropout_add_layer_norm(const Var& x, const Var& in, const Var& weight, const Var& bias,
                                  const Var& ln_weight, const Var& ln_bias, double p, bool training, Generator& gen,
                                  double eps) {
  const Tensor& X = x.value();
  const Tensor& I = in.value();
  const Tensor& W = weight.value();
  const int64_t C = X.dim(-1), rows = X.numel() / C, K = I.dim(-1);
  DG_CHECK(W.ndim() == 2 && W.dim(0) == C && W.dim(1) == K && bias.shape() == Shape{C} && I.numel() == rows * K,
           "linear_dropout_add_layer_norm: ", I.describe(), " · ", W.describe(), "ᵀ + ", bias.value().describe(),
           " does not fit the residual ", X.describe());
  DG_CHECK(ln_weight.shape() == Shape{C} && ln_bias.shape() == Shape{C}, "linear_dropout_add_layer_norm: norm ",
           ln_weight.value().describe(), " and ", ln_bias.value().describe(), " must be (", C, ",)");
  const DropoutMask mask = DropoutMask::draw(gen, p, training);
  Tensor sum = Tensor::empty(X.shape(), "residual");  // (rows, C) saved
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  Tensor mean = Tensor::empty(Shape{rows}), rstd = Tensor::empty(Shape{rows});  // (rows,)
  {
    Tensor a = Tensor::empty(Shape{rows, C});  // (rows, C) the projection, freed here
    linear_forward(rows, I.data(), W, bias.value().data(), a.data());
    add_dropout_layernorm_forward(X.data(), a.data(), mask, ln_weight.value().data(), ln_bias.value().data(),
                                  sum.data(), y.data(), mean.data(), rstd.data(), rows, C, eps);
  }
  Tensor vi = I, vw = W, vlw = ln_weight.value();
  return record(y, "linear_dropout_add_layer_norm", {&x, &in, &weight, &bias, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  Tensor dsum = Tensor::empty(sum.shape());  // (rows, C) = dx
                  Tensor da = Tensor::empty(Shape{rows, C});  // (rows, C)
                  Tensor dlw = Tensor::zeros(Shape{C}), dlb = Tensor::zeros(Shape{C});
                  add_dropout_layernorm_backward(sum.data(), mask, vlw.data(), mean.data(), rstd.data(),
                                                 c.grad_output().data(), dsum.data(), da.data(), dlw.data(),
                                                 dlb.data(), rows, C);
                  if (c.wants(1)) {
                    Tensor din = Tensor::empty(vi.shape());  // (rows, K) = da · W
                    gemm(false, false, rows, K, C, da.data(), vw.data(), 0, din.data());
                    c.add(1, din);
                  }
                  if (c.wants(2)) {
                    Tensor dw = Tensor::empty(vw.shape());  // (C, K) = daᵀ · in
                    gemm(true, false, C, K, rows, da.data(), vi.data(), 0, dw.data());
                    c.add(2, dw);
                  }
                  if (c.wants(3)) c.add(3, sum_to_shape(da, Shape{C}));
                  if (c.wants(4)) c.add(4, dlw);
                  if (c.wants(5)) c.add(5, dlb);
                  if (c.wants(0)) c.add(0, dsum);
                });
}

Var feed_forward_residual(const Var& x, const Var& h, const Var& weight, const Var& bias, const Var& ln_weight,
                          const Var& ln_bias, double p_in, double p_out, bool training, Generator& gen, double eps) {
  const Tensor& X = x.value();
  const Tensor& H = h.value();
  const Tensor& W = weight.value();
  const int64_t C = X.dim(-1), rows = X.numel() / C, F = H.dim(-1);
  DG_CHECK(W.ndim() == 2 && W.dim(0) == C && W.dim(1) == F && bias.shape() == Shape{C} && H.numel() == rows * F,
           "feed_forward_residual: ", H.describe(), " · ", W.describe(), "ᵀ + ", bias.value().describe(),
           " does not fit the residual ", X.describe());
  DG_CHECK(ln_weight.shape() == Shape{C} && ln_bias.shape() == Shape{C}, "feed_forward_residual: norm ",
           ln_weight.value().describe(), " and ", ln_bias.value().describe(), " must be (", C, ",)");
  const DropoutMask mask_in = DropoutMask::draw(gen, p_in, training);
  const DropoutMask mask_out = DropoutMask::draw(gen, p_out, training);
  Tensor sum = Tensor::empty(X.shape(), "residual");  // (rows, C) saved
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  Tensor mean = Tensor::empty(Shape{rows}), rstd = Tensor::empty(Shape{rows});  // (rows,)
  {
    Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) temporary
    gelu_dropout_forward(H.data(), mask_in, act.data(), rows * F);
    Tensor f = Tensor::empty(Shape{rows, C});  // (rows, C) temporary
    linear_forward(rows, act.data(), W, bias.value().data(), f.data());
    add_dropout_layernorm_forward(X.data(), f.data(), mask_out, ln_weight.value().data(), ln_bias.value().data(),
                                  sum.data(), y.data(), mean.data(), rstd.data(), rows, C, eps);
  }
  Tensor vh = H, vw = W, vlw = ln_weight.value();
  return record(y, "feed_forward_residual", {&x, &h, &weight, &bias, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  Tensor dsum = Tensor::empty(sum.shape());  // (rows, C) = dx
                  Tensor df = Tensor::empty(Shape{rows, C});  // (rows, C)
                  Tensor dlw = Tensor::zeros(Shape{C}), dlb = Tensor::zeros(Shape{C});
                  add_dropout_layernorm_backward(sum.data(), mask_out, vlw.data(), mean.data(), rstd.data(),
                                                 c.grad_output().data(), dsum.data(), df.data(), dlw.data(),
                                                 dlb.data(), rows, C);
                  if (c.wants(0)) c.add(0, dsum);
                  if (c.wants(4)) c.add(4, dlw);
                  if (c.wants(5)) c.add(5, dlb);
                  if (c.wants(3)) c.add(3, sum_to_shape(df, Shape{C}));
                  if (c.wants(2)) {
                    Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) recomputed
                    gelu_dropout_forward(vh.data(), mask_in, act.data(), rows * F);
                    Tensor dw = Tensor::empty(vw.shape());  // (C, F) = dfᵀ · act
                    gemm(true, false, C, F, rows, df.data(), act.data(), 0, dw.data());
                    c.add(2, dw);
                  }
                  if (c.wants(1)) {
                    Tensor dact = Tensor::empty(Shape{rows, F});  // (rows, F) = df · W
                    gemm(false, false, rows, F, C, df.data(), vw.data(), 0, dact.data());
                    Tensor dh = Tensor::empty(vh.shape());
                    gelu_dropout_backward(vh.data(), mask_in, dact.data(), dh.data(), rows * F);
                    c.add(1, dh);
                  }
                });
}

DG_NAMESPACE_END
