// Attention and rotary: the fused kernels' forward and backward passes against their naive
// references, and the ops' errors. Their gradients by central differences are the
// self_attention, local_attention and rotary rows of the op table (test_op_gradients.cpp).
#include <catch2/catch.hpp>
#include <cfloat>
#include <cmath>

#include "autograd/ops_attention.hpp"
#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include "tensor/attention.hpp"
#include "tensor/rotary.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_uniform;

namespace {

void compare_with_reference(const AttentionLayout& s, bool with_dropout) {
  const int64_t B = s.batch, L = s.len, H = s.heads, C = H * s.head_dim;
  Tensor in = random_uniform(Shape{B * L, s.in_stride}, 1, -2, 2);
  Generator g(7);
  const DropoutMask kp = DropoutMask::draw(g, 0.2, with_dropout);
  Tensor p1 = Tensor::empty(Shape{B, H, L, L}), p2 = p1.clone();
  Tensor o1 = Tensor::empty(Shape{B * L, C}), o2 = o1.clone();
  attention_forward(s, in.data(), kp, p1.data(), o1.data());
  attention_forward_ref(s, in.data(), kp, p2.data(), o2.data());
  CHECK(max_abs_diff(p1, p2) < 1e-12);
  CHECK(max_abs_diff(o1, o2) < 1e-12);
  Tensor dout = random_uniform(Shape{B * L, C}, 3);
  // The gradient buffers start as NaN: the kernels overwrite them (the rule in autograd/var.hpp).
  const real nan = std::nan("");
  Tensor d1 = Tensor::full(in.shape(), nan), d2 = Tensor::full(in.shape(), nan);
  attention_backward(s, in.data(), kp, p1.data(), dout.data(), d1.data());
  attention_backward_ref(s, in.data(), kp, p2.data(), dout.data(), d2.data());
  CHECK(max_abs_diff(d1, d2) < 1e-12);
  // Without stored probabilities: the forward pass keeps none, the backward pass recomputes.
  Tensor o3 = Tensor::empty(o1.shape()), d3 = Tensor::full(in.shape(), nan);
  attention_forward(s, in.data(), kp, nullptr, o3.data());
  attention_backward(s, in.data(), kp, nullptr, dout.data(), d3.data());
  CHECK(max_abs_diff(o3, o1) < 1e-14);
  CHECK(max_abs_diff(d3, d1) < 1e-14);
  // Disallowed keys get exactly zero probability.
  if (s.window > 0)
    for (int64_t i = 0; i < L; ++i)
      for (int64_t j = 0; j < L; ++j) {
        const bool allowed = j <= i && j / s.window >= i / s.window - 1;
        if (!allowed) REQUIRE(p1[i * L + j] == 0);
        else REQUIRE(p1[i * L + j] > 0);
      }
}
}  // namespace

TEST_CASE("attention: the packed self-attention kernel matches the naive reference") {
  compare_with_reference(AttentionLayout::packed(2, 9, 2, 4), false);
  compare_with_reference(AttentionLayout::packed(2, 9, 2, 4), true);
}

TEST_CASE("attention: the cross-local attention kernel matches the naive reference (window, causal, look-back)") {
  compare_with_reference(AttentionLayout::shared(2, 33, 2, 4, 11), false);
  compare_with_reference(AttentionLayout::shared(1, 22, 3, 2, 11), true);
  // The first key of each query: windows of 11, one window back.
  CHECK(attention_first_key(0, 11) == 0);
  CHECK(attention_first_key(10, 11) == 0);
  CHECK(attention_first_key(21, 11) == 0);
  CHECK(attention_first_key(22, 11) == 11);
  CHECK(attention_first_key(32, 11) == 11);
  CHECK(attention_first_key(40, 11) == 22);
}

TEST_CASE("attention: the rotary kernel matches the reference and its inverse undoes it") {
  const int64_t B = 2, L = 5, H = 3, hd = 4;
  Tensor x = random_uniform(Shape{B, L, H * hd}, 5);
  Tensor y1 = Tensor::empty(x.shape()), y2 = Tensor::empty(x.shape()), back = Tensor::empty(x.shape());
  RotaryTable t = make_rotary_table(L, hd, 2);
  rotary_apply(t, x.data(), y1.data(), B, H, false);
  rotary_apply_ref(x.data(), y2.data(), B, L, H, hd, 2, false);
  CHECK(max_abs_diff(y1, y2) < 1e-13);
  rotary_apply(t, y1.data(), back.data(), B, H, true);
  CHECK(max_abs_diff(back, x) < 1e-13);
  // Hand value: head 0 of row l = 0 (position 2), k = 0: f = 2.
  const double u1 = x[0], u2 = x[2];
  CHECK(y1[0] == Approx(u1 * std::cos(2.0) - u2 * std::sin(2.0)).epsilon(1e-12));
  CHECK(y1[2] == Approx(u2 * std::cos(2.0) + u1 * std::sin(2.0)).epsilon(1e-12));
}

TEST_CASE("attention: the cross-local attention rejects a length that is not a multiple of the window") {
  Generator gen(0);
  Var u(random_uniform(Shape{1, 20, 4}, 1));
  CHECK_THROWS_WITH(local_self_attention(u, 2, 11, 0.0, false, gen), Catch::Contains("multiple of the attention window"));
}

TEST_CASE("attention: regenerated dropout masks: block fill equals element-wise draws, rate and scale") {
  Generator g(5);
  const DropoutMask m = DropoutMask::draw(g, 0.25, true);
  std::vector<real> a(1000);
  m.fill(37, 1000, a.data());  // an unaligned start
  int64_t kept = 0;
  for (int64_t k = 0; k < 1000; ++k) {
    REQUIRE(a[k] == (m.keep(37 + k) ? real(1 / 0.75) : real(0)));
    kept += a[k] != 0;
  }
  CHECK(kept > 700);
  CHECK(kept < 800);
  std::vector<real> b(5);
  m.fill(1000 + 37 - 5, 5, b.data());
  for (int k = 0; k < 5; ++k) CHECK(b[k] == a[1000 - 5 + k]);
  const DropoutMask off = DropoutMask::draw(g, 0.25, false);
  off.fill(0, 5, b.data());
  for (int k = 0; k < 5; ++k) CHECK(b[k] == 1);
}
