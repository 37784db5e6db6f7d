#include "autograd/ops_fused.hpp"

#include <algorithm>

#include "autograd/autocast.hpp"
#include "tensor/activations.hpp"
#include "tensor/fused.hpp"
#include "tensor/linear_bf16.hpp"
#include "tensor/linear_products.hpp"
#include "tensor/threads.hpp"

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
  const int64_t C = X.dim(-1), rows = X.numel() / C;
  const DropoutMask mask = DropoutMask::draw(gen, p, training, rows * C);
  Tensor a = Tensor::empty(Shape{rows, C});  // (rows, C) the projection, not kept
  const Precision precision = autocast_precision();  // of this op's three products
  linear_forward(rows, I.data(), W, bias.value().data(), a.data(), precision);
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  const ResidualNorm norm(X, a.data(), mask, ln_weight, ln_bias, eps, y.data());
  a = Tensor();
  const Shape in_shape = I.shape();
  Tensor vi = I, vw = W;
  return record(y, "linear_dropout_add_layer_norm", {&x, &in, &weight, &bias, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  const ResidualNorm::Grads g = norm.backward(c.grad_output());
                  Tensor din = c.wants(1) ? Tensor::empty(in_shape) : Tensor();  // (rows, K) = da · W
                  Tensor dw = c.wants(2) ? Tensor::empty(vw.shape()) : Tensor();  // (C, K) = daᵀ · in
                  Tensor db = c.wants(3) ? Tensor::empty(Shape{C}) : Tensor();     // (C,) = Σ_rows da
                  linear_backward(rows, g.df.data(), vw, vi.data(), c.wants(1) ? din.data() : nullptr,
                                  c.wants(2) ? dw.data() : nullptr, c.wants(3) ? db.data() : nullptr, precision);
                  if (c.wants(1)) c.add(1, din);
                  if (c.wants(2)) c.add(2, dw);
                  if (c.wants(3)) c.add(3, db);
                  if (c.wants(4)) c.add(4, g.dln_weight);
                  if (c.wants(5)) c.add(5, g.dln_bias);
                  if (c.wants(0)) c.add(0, g.dx);
                });
}

namespace {
// h's bf16 bits kept in a Tensor's storage (counted, named, from the block cache like any
// activation): n uint16 values in ⌈2n / sizeof(real)⌉ elements, only ever read as uint16.
Tensor bf16_bits_tensor(int64_t n, const char* name) {
  return Tensor::empty(Shape{(2 * n + int64_t(sizeof(real)) - 1) / int64_t(sizeof(real))}, name);
}
uint16_t* bits_of(Tensor& t) { return reinterpret_cast<uint16_t*>(t.data()); }
const uint16_t* bits_of(const Tensor& t) { return reinterpret_cast<const uint16_t*>(t.data()); }

// y (n,) += x (n,)
void add_in_place(real* y, const real* x, int64_t n) {
  parallel_for(n, 1, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) y[i] += x[i];
  });
}  // values per task: a block stays in L1/L2
}  // namespace

Var feed_forward_block(const Var& x, const Var& w1, const Var& b1, const Var& w2, const Var& b2, const Var& ln_weight,
                       const Var& ln_bias, double p_in, double p_out, bool training, Generator& gen, double eps) {
  const Tensor& X = x.value();
  const Tensor& W1 = w1.value();
  const Tensor& W2 = w2.value();
  DG_CHECK(X.ndim() >= 1 && W1.ndim() == 2 && W1.dim(1) == X.dim(-1) && b1.shape() == Shape{W1.dim(0)},
           "feed_forward_block: ", X.describe(), " · ", W1.describe(), "ᵀ + ", b1.value().describe(), " does not fit");
  const int64_t C = X.dim(-1), rows = X.numel() / C, F = W1.dim(0);
  Tensor h = Tensor::empty(Shape{rows, F}, "ffn.h");  // (rows, F) = x · w1ᵀ + b1
  // Its shape follows linear_dropout_add_layer_norm's; what they share is check_residual_linear and ResidualNorm.
  check_residual_linear("feed_forward_block", X, h, w2, b2, ln_weight, ln_bias);
  const DropoutMask mask_in = DropoutMask::draw(gen, p_in, training, rows * F);
  const DropoutMask mask_out = DropoutMask::draw(gen, p_out, training, rows * C);
  const Precision precision = autocast_precision();  // of this op's six products
  linear_forward(rows, X.data(), W1, b1.value().data(), h.data(), precision);
  // Under autocast bf16 h is kept as bf16 bits and the activation lives only in bf16, in rows
  // of Fp values (pairs for the products; an odd F's pad zero): no float32 copy of either
  // outlives the product that made it.
  const bool bf16 = linear_bf16_applies(precision, W1, rows) && linear_bf16_applies(precision, W2, rows);
  const int64_t Fp = F + F % 2;
  Tensor h_bits = bf16 ? bf16_bits_tensor(rows * F, "ffn.h.bf16") : Tensor();  // (rows, F) uint16
  Tensor act;  // (rows, Fp) bf16 bits or (rows, F) float32, not kept: recomputed in the backward pass
  Tensor f = Tensor::empty(Shape{rows, C});  // (rows, C) not kept
  if (bf16) {
    act = bf16_bits_tensor(rows * Fp, "ffn.act.bf16");
    round_gelu_bf16(h.data(), bits_of(h_bits), bits_of(act), rows, F, Fp, mask_in);
    h = Tensor();
    linear_bf16_forward_rounded(rows, bits_of(act), Fp, W2, b2.value().data(), f.data());
  } else {
    act = Tensor::empty(Shape{rows, F});
    gelu_forward(h.data(), act.data(), rows * F, mask_in);
    linear_forward(rows, act.data(), W2, b2.value().data(), f.data(), precision);
  }
  const Tensor kept_h = h;  // (rows, F) float32 h, or none (h_bits)
  h = Tensor();
  Tensor y = Tensor::empty(X.shape(), "layer_norm");  // (rows, C)
  // The temporaries go after the norm has taken the residual sum it keeps (rows, C): freed
  // before, the block cache would hand bf16 act's block (twice those bytes) to that kept sum.
  const ResidualNorm norm(X, f.data(), mask_out, ln_weight, ln_bias, eps, y.data());
  act = Tensor();
  f = Tensor();
  const Shape x_shape = X.shape();
  Tensor vx = X, vw1 = W1, vw2 = W2;
  return record(y, "feed_forward_block", {&x, &w1, &b1, &w2, &b2, &ln_weight, &ln_bias},
                [=](const BackwardContext& c) {
                  ResidualNorm::Grads g = norm.backward(c.grad_output());
                  if (c.wants(5)) c.add(5, g.dln_weight);
                  if (c.wants(6)) c.add(6, g.dln_bias);
                  const bool wants_dh = c.wants(0) || c.wants(1) || c.wants(2);
                  Tensor db2 = c.wants(4) ? Tensor::empty(Shape{C}) : Tensor();  // (C,) = Σ_rows df
                  real* const db2_out = c.wants(4) ? db2.data() : nullptr;
                  if (c.wants(3)) {  // dw2 (C, F) = dfᵀ · act, with db2 from the same pass over df
                    Tensor dw2 = Tensor::empty(vw2.shape());
                    if (bf16) {
                      Tensor act = bf16_bits_tensor(rows * Fp, "ffn.act.bf16");  // (rows, Fp) recomputed
                      gelu_bf16(bits_of(h_bits), bits_of(act), rows, F, Fp, mask_in);
                      linear_bf16_weight_grad_rounded(rows, g.df.data(), bits_of(act), Fp, vw2, dw2.data(), db2_out);
                    } else {
                      Tensor act = Tensor::empty(Shape{rows, F});  // (rows, F) recomputed
                      gelu_forward(kept_h.data(), act.data(), rows * F, mask_in);
                      linear_backward(rows, g.df.data(), vw2, act.data(), nullptr, dw2.data(), db2_out, precision);
                    }
                    c.add(3, dw2);
                  } else if (db2_out) {
                    linear_backward(rows, g.df.data(), vw2, nullptr, nullptr, nullptr, db2_out, precision);
                  }
                  if (c.wants(4)) c.add(4, db2);
                  if (!wants_dh) {
                    if (c.wants(0)) c.add(0, g.dx);
                    return;
                  }
                  // (rows, F) = (df · w2) ⊙ GELU'(h) ⊙ mask_in, the GELU step in place
                  Tensor dh = Tensor::empty(Shape{rows, F});
                  linear_backward(rows, g.df.data(), vw2, nullptr, dh.data(), nullptr, nullptr, precision);
                  if (bf16) gelu_backward_bf16(bits_of(h_bits), dh.data(), dh.data(), rows * F, mask_in);
                  else gelu_backward(kept_h.data(), dh.data(), dh.data(), rows * F, mask_in);
                  g.df = Tensor();  // released before linear1's products, which are the block's largest
                  Tensor dx = c.wants(0) ? Tensor::empty(x_shape) : Tensor();     // (rows, C) = dh · w1
                  Tensor dw1 = c.wants(1) ? Tensor::empty(vw1.shape()) : Tensor();  // (F, C) = dhᵀ · x
                  Tensor db1 = c.wants(2) ? Tensor::empty(Shape{F}) : Tensor();     // (F,) = Σ_rows dh
                  linear_backward(rows, dh.data(), vw1, vx.data(), c.wants(0) ? dx.data() : nullptr,
                                  c.wants(1) ? dw1.data() : nullptr, c.wants(2) ? db1.data() : nullptr, precision);
                  dh = Tensor();
                  if (c.wants(2)) c.add(2, db1);
                  if (c.wants(1)) c.add(1, dw1);
                  if (!c.wants(0)) return;
                  // x's two paths, the residual's and linear1's, summed here into dx: one buffer
                  // where two contributions would take a third for their sum.
                  add_in_place(dx.data(), g.dx.data(), rows * C);
                  g.dx = Tensor();
                  c.add(0, dx);
                });
}

DG_NAMESPACE_END
