#include "autograd/ops_fused.hpp"

#include "autograd/autocast.hpp"
#include "tensor/broadcast.hpp"
#include "tensor/activations.hpp"
#include "tensor/fused.hpp"
#include "tensor/gemm.hpp"
#include "tensor/gemm_bf16.hpp"
#include "tensor/linear_bf16.hpp"
#include "tensor/linear_forward.hpp"

DG_NAMESPACE_BEGIN

namespace {
// What both ops share: the shape checks, and the post-norm residual y = LayerNorm(x + drop(f))
// around a projection f, with its saved sum and row statistics.
void check_residual_linear(const char* op, const Tensor& X, const Tensor& I, const Var& weight, const Var& bias,
                           const Var& ln_weight, const Var& ln_bias) {
  const Tensor& W = weight.value();
  const int64_t C = X.dim(-1), rows = X.numel() / C, K = I.dim(-1);
  DG_CHECK(W.ndim() == 2 && W.dim(0) == C && W.dim(1) == K && bias.shape() == Shape{C} && I.numel() == rows * K, op,
           ": ", I.describe(), " · ", W.describe(), "ᵀ + ", bias.value().describe(), " does not fit the residual ",
           X.describe());
  DG_CHECK(ln_weight.shape() == Shape{C} && ln_bias.shape() == Shape{C}, op, ": norm ", ln_weight.value().describe(),
           " and ", ln_bias.value().describe(), " must be (", C, ",)");
}

// Only what the backward pass needs is a member, so a closure holding one keeps nothing else.
struct ResidualNorm {
  Tensor sum, mean, rstd;  // (rows, C), (rows,), (rows,) saved
  DropoutMask mask;        // on f
  Tensor ln_weight;        // (C,)

  //   x, f (rows, C) -> y (rows, C)
  ResidualNorm(const Tensor& X, const real* f, const DropoutMask& m, const Var& lnw, const Var& lnb, double eps,
               real* y)
      : sum(Tensor::empty(X.shape(), "residual")),
        mean(Tensor::empty(Shape{X.numel() / X.dim(-1)})),
        rstd(Tensor::empty(Shape{X.numel() / X.dim(-1)})),
        mask(m),
        ln_weight(lnw.value()) {
    add_dropout_layernorm_forward(X.data(), f, mask, lnw.value().data(), lnb.value().data(), sum.data(), y,
                                  mean.data(), rstd.data(), rows(), width(), eps);
  }
  int64_t width() const { return sum.dim(-1); }
  int64_t rows() const { return sum.numel() / width(); }

  // dy -> dx (= dsum), df, and the norm's weight and bias gradients.
  struct Grads {
    Tensor dx, df, dln_weight, dln_bias;
  };
  Grads backward(const Tensor& dy) const {
    const int64_t C = width(), R = rows();
    Grads g{Tensor::empty(sum.shape()), Tensor::empty(Shape{R, C}), Tensor::empty(Shape{C}), Tensor::empty(Shape{C})};
    add_dropout_layernorm_backward(sum.data(), mask, ln_weight.data(), mean.data(), rstd.data(), dy.data(),
                                   g.dx.data(), g.df.data(), g.dln_weight.data(), g.dln_bias.data(), R, C);
    return g;
  }
};
}  // namespace

Var linear_dropout_add_layer_norm(const Var& x, const Var& in, const Var& weight, const Var& bias,
                                  const Var& ln_weight, const Var& ln_bias, double p, bool training, Generator& gen,
                                  double eps) {
  const Tensor& X = x.value();
  const Tensor& I = in.value();
  const Tensor& W = weight.value();
  check_residual_linear("linear_dropout_add_layer_norm", X, I, weight, bias, ln_weight, ln_bias);
  const int64_t C = X.dim(-1), rows = X.numel() / C, K = I.dim(-1);
  const DropoutMask mask = DropoutMask::draw(gen, p, training, rows * C);
  Tensor a = Tensor::empty(Shape{rows, C});  // (rows, C) the projection, not kept
  const Precision precision = autocast_precision();  // of this op's three products
  // bf16 (autocast): the weight rounded once per step, the gradient once for both products.
  const bool rounded_once = linear_bf16_applies(precision, W, rows);
  if (rounded_once) linear_bf16_forward(rows, I.data(), W, bias.value().data(), a.data());
  else linear_forward(rows, I.data(), W, bias.value().data(), a.data(), precision);
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  const ResidualNorm norm(X, a.data(), mask, ln_weight, ln_bias, eps, y.data());
  a = Tensor();
  const Shape in_shape = I.shape();
  Tensor vi = I, vw = W;
  return record(y, "linear_dropout_add_layer_norm", {&x, &in, &weight, &bias, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  const ResidualNorm::Grads g = norm.backward(c.grad_output());
                  if (rounded_once) {
                    Tensor din = c.wants(1) ? Tensor::empty(in_shape) : Tensor();  // (rows, K) = da · W
                    Tensor dw = c.wants(2) ? Tensor::empty(vw.shape()) : Tensor();  // (C, K) = daᵀ · in
                    linear_bf16_backward(rows, g.df.data(), vw, vi.data(), c.wants(1) ? din.data() : nullptr,
                                         c.wants(2) ? dw.data() : nullptr);
                    if (c.wants(1)) c.add(1, din);
                    if (c.wants(2)) c.add(2, dw);
                  }
                  if (!rounded_once && c.wants(1)) {
                    Tensor din = Tensor::empty(in_shape);  // (rows, K) = da · W
                    gemm_in(precision, false, false, rows, K, C, g.df.data(), vw.data(), 0, din.data());
                    c.add(1, din);
                  }
                  if (!rounded_once && c.wants(2)) {
                    Tensor dw = Tensor::empty(vw.shape());  // (C, K) = daᵀ · in
                    gemm_in(precision, true, false, C, K, rows, g.df.data(), vi.data(), 0, dw.data());
                    c.add(2, dw);
                  }
                  if (c.wants(3)) c.add(3, sum_to_shape(g.df, Shape{C}));
                  if (c.wants(4)) c.add(4, g.dln_weight);
                  if (c.wants(5)) c.add(5, g.dln_bias);
                  if (c.wants(0)) c.add(0, g.dx);
                });
}

Var feed_forward_residual(const Var& x, const Var& h, const Var& weight, const Var& bias, const Var& ln_weight,
                          const Var& ln_bias, double p_in, double p_out, bool training, Generator& gen, double eps) {
  const Tensor& X = x.value();
  // Its shape follows linear_dropout_add_layer_norm's; what they share is check_residual_linear and ResidualNorm.
  const Tensor& H = h.value();
  const Tensor& W = weight.value();
  check_residual_linear("feed_forward_residual", X, H, weight, bias, ln_weight, ln_bias);
  const int64_t C = X.dim(-1), rows = X.numel() / C, F = H.dim(-1);
  const DropoutMask mask_in = DropoutMask::draw(gen, p_in, training, rows * F);
  const DropoutMask mask_out = DropoutMask::draw(gen, p_out, training, rows * C);
  Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) not kept: recomputed in the backward pass
  gelu_forward(H.data(), act.data(), rows * F, mask_in);
  Tensor f = Tensor::empty(Shape{rows, C});  // (rows, C) not kept
  const Precision precision = autocast_precision();  // of this op's three products
  // bf16 (autocast): the weight rounded once per step, the gradient once for both products.
  const bool rounded_once = linear_bf16_applies(precision, W, rows);
  if (rounded_once) linear_bf16_forward(rows, act.data(), W, bias.value().data(), f.data());
  else linear_forward(rows, act.data(), W, bias.value().data(), f.data(), precision);
  act = Tensor();
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  const ResidualNorm norm(X, f.data(), mask_out, ln_weight, ln_bias, eps, y.data());
  f = Tensor();
  Tensor vh = H, vw = W;
  return record(y, "feed_forward_residual", {&x, &h, &weight, &bias, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  const ResidualNorm::Grads g = norm.backward(c.grad_output());
                  if (c.wants(0)) c.add(0, g.dx);
                  if (c.wants(4)) c.add(4, g.dln_weight);
                  if (c.wants(5)) c.add(5, g.dln_bias);
                  if (c.wants(3)) c.add(3, sum_to_shape(g.df, Shape{C}));
                  if (rounded_once && (c.wants(1) || c.wants(2))) {
                    Tensor act = c.wants(2) ? Tensor::empty(Shape{rows, F}) : Tensor();  // (rows, F) recomputed
                    if (c.wants(2)) gelu_forward(vh.data(), act.data(), rows * F, mask_in);
                    Tensor dw = c.wants(2) ? Tensor::empty(vw.shape()) : Tensor();  // (C, F) = dfᵀ · act
                    Tensor dact = c.wants(1) ? Tensor::empty(Shape{rows, F}) : Tensor();  // (rows, F) = df · W
                    linear_bf16_backward(rows, g.df.data(), vw, c.wants(2) ? act.data() : nullptr,
                                         c.wants(1) ? dact.data() : nullptr, c.wants(2) ? dw.data() : nullptr);
                    act = Tensor();
                    if (c.wants(2)) c.add(2, dw);
                    if (c.wants(1)) {
                      Tensor dh = Tensor::empty(vh.shape());
                      gelu_backward(vh.data(), dact.data(), dh.data(), rows * F, mask_in);
                      c.add(1, dh);
                    }
                  }
                  if (!rounded_once && c.wants(2)) {
                    Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) recomputed
                    gelu_forward(vh.data(), act.data(), rows * F, mask_in);
                    Tensor dw = Tensor::empty(vw.shape());  // (C, F) = dfᵀ · act
                    gemm_in(precision, true, false, C, F, rows, g.df.data(), act.data(), 0, dw.data());
                    c.add(2, dw);
                  }
                  if (!rounded_once && c.wants(1)) {
                    Tensor dact = Tensor::empty(Shape{rows, F});  // (rows, F) = df · W
                    gemm_in(precision, false, false, rows, F, C, g.df.data(), vw.data(), 0, dact.data());
                    Tensor dh = Tensor::empty(vh.shape());
                    gelu_backward(vh.data(), dact.data(), dh.data(), rows * F, mask_in);
                    c.add(1, dh);
                  }
                });
}

DG_NAMESPACE_END
