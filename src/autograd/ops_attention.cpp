#include "autograd/ops_attention.hpp"

#include "autograd/autocast.hpp"

#include "tensor/attention.hpp"
#include "tensor/rotary.hpp"

DG_NAMESPACE_BEGIN

Var rotary(const Var& x, int64_t heads, int64_t pos0) {
  const Tensor& X = x.value();
  DG_CHECK(X.ndim() == 3, "rotary: input must be (B, L, C), got ", X.describe());
  const int64_t B = X.dim(0), L = X.dim(1), C = X.dim(2);
  DG_CHECK(heads > 0 && C % heads == 0 && (C / heads) % 2 == 0, "rotary: ", C, " channels do not split into ", heads,
           " heads of even width (", X.describe(), ")");
  auto table = std::make_shared<RotaryTable>(make_rotary_table(L, C / heads, pos0));
  Tensor y = Tensor::empty(X.shape(), "rotary");  // (B, L, C)
  rotary_apply(*table, X.data(), y.data(), B, heads, false);
  return record(y, "rotary", {&x}, [table, B, heads](const BackwardContext& c) {
    Tensor dx = Tensor::empty(c.grad_output().shape());  // (B, L, C)
    rotary_apply(*table, c.grad_output().data(), dx.data(), B, heads, true);
    c.add(0, dx);
  });
}

namespace {
// Shared by both attention kinds: draws the dropout mask, runs the kernels, records backward.
Var attention_op(const Var& in, const AttentionLayout& s, double p, bool training, Generator& gen, const char* op) {
  DG_CHECK(p >= 0 && p < 1, op, ": dropout probability must be in [0, 1), got ", p);
  const int64_t C = s.heads * s.head_dim;
  // The probabilities are not kept: the backward pass recomputes them (B·H·L² values saved).
  const DropoutMask mask = DropoutMask::draw(gen, p, training, s.batch * s.heads * s.len * s.len);  // (B, H, L, L)
  Tensor out = Tensor::empty(Shape{s.batch, s.len, C}, op);  // (B, L, C)
  const Precision precision = autocast_precision();  // of the forward and backward products
  attention_forward(s, in.value().data(), mask, nullptr, out.data(), precision);
  Tensor vin = in.value();
  return record(out, op, {&in}, [=](const BackwardContext& c) {
    Tensor din = Tensor::empty(vin.shape());
    attention_backward(s, vin.data(), mask, nullptr, c.grad_output().data(), din.data(), precision);
    c.add(0, din);
  });
}
}  // namespace

Var packed_self_attention(const Var& qkv, int64_t heads, double p, bool training, Generator& gen) {
  const Tensor& X = qkv.value();
  DG_CHECK(X.ndim() == 3 && X.dim(2) % 3 == 0, "self-attention: packed input must be (B, L, 3C), got ",
           X.describe());
  const int64_t C = X.dim(2) / 3;
  DG_CHECK(heads > 0 && C % heads == 0, "self-attention: width ", C, " does not split into ", heads, " heads");
  return attention_op(qkv, AttentionLayout::packed(X.dim(0), X.dim(1), heads, C / heads), p, training, gen,
                      "self_attention");
}

Var local_self_attention(const Var& u, int64_t heads, int64_t window, double p, bool training, Generator& gen) {
  const Tensor& X = u.value();
  DG_CHECK(X.ndim() == 3, "local attention: input must be (B, M, C), got ", X.describe());
  const int64_t C = X.dim(2);
  DG_CHECK(window > 0 && X.dim(1) % window == 0, "local attention: the window length M = ", X.dim(1),
           " must be a multiple of the attention window ", window);
  DG_CHECK(heads > 0 && C % heads == 0, "local attention: width ", C, " does not split into ", heads, " heads");
  return attention_op(u, AttentionLayout::shared(X.dim(0), X.dim(1), heads, C / heads, window), p, training, gen,
                      "local_attention");
}

DG_NAMESPACE_END
