// Fused transformer-layer kernels against their references, their gradients, and the fused
// layer against the composed one.
#include <catch2/catch.hpp>

#include "autograd/gradcheck.hpp"
#include "autograd/ops.hpp"
#include "autograd/ops_fused.hpp"
#include "nn/transformer.hpp"
#include "tensor/activations.hpp"
#include "tensor/fused.hpp"

using namespace dg;
using dgtest::random_tensor;

TEST_CASE("gelu_dropout and add_dropout_layernorm kernels match their references") {
  Generator g(3);
  for (bool training : {false, true}) {
    const DropoutMask m = DropoutMask::draw(g, 0.3, training);
    Tensor h = random_tensor(Shape{7, 150}, 1, -4, 4);
    Tensor y1 = Tensor::empty(h.shape()), y2 = Tensor::empty(h.shape());
    gelu_forward(h.data(), y1.data(), h.numel(), m);
    gelu_forward_ref(h.data(), y2.data(), h.numel(), m);
    for (int64_t i = 0; i < h.numel(); ++i) REQUIRE(y1[i] == Approx(y2[i]).margin(1e-15));
    Tensor x = random_tensor(Shape{5, 12}, 2), a = random_tensor(Shape{5, 12}, 3);
    Tensor w = random_tensor(Shape{12}, 4), b = random_tensor(Shape{12}, 5);
    Tensor sum = Tensor::empty(x.shape()), z1 = Tensor::empty(x.shape()), z2 = Tensor::empty(x.shape());
    Tensor mean = Tensor::empty(Shape{5}), rstd = Tensor::empty(Shape{5});
    add_dropout_layernorm_forward(x.data(), a.data(), m, w.data(), b.data(), sum.data(), z1.data(), mean.data(),
                                  rstd.data(), 5, 12, 1e-5);
    add_dropout_layernorm_forward_ref(x.data(), a.data(), m, w.data(), b.data(), z2.data(), 5, 12, 1e-5);
    for (int64_t i = 0; i < x.numel(); ++i) REQUIRE(z1[i] == Approx(z2[i]).margin(1e-12));
  }
}

TEST_CASE("gradients of linear_dropout_add_layer_norm, dropout on") {
  const std::vector<Tensor> inputs{random_tensor(Shape{2, 3, 6}, 1), random_tensor(Shape{2, 3, 5}, 2),
                                   random_tensor(Shape{6, 5}, 3),    random_tensor(Shape{6}, 4),
                                   random_tensor(Shape{6}, 5),       random_tensor(Shape{6}, 6)};
  auto f = [](const std::vector<Var>& v) {
    Generator g(11);
    return linear_dropout_add_layer_norm(v[0], v[1], v[2], v[3], v[4], v[5], 0.3, true, g);
  };
  CHECK_GRADIENTS(f, inputs, 1e-6);
}

TEST_CASE("gradients of feed_forward_residual, both dropouts on") {
  const std::vector<Tensor> inputs{random_tensor(Shape{2, 3, 6}, 1), random_tensor(Shape{2, 3, 10}, 2, -3, 3),
                                   random_tensor(Shape{6, 10}, 3),   random_tensor(Shape{6}, 4),
                                   random_tensor(Shape{6}, 5),       random_tensor(Shape{6}, 6)};
  auto f = [](const std::vector<Var>& v) {
    Generator g(12);
    return feed_forward_residual(v[0], v[1], v[2], v[3], v[4], v[5], 0.3, 0.2, true, g);
  };
  CHECK_GRADIENTS(f, inputs, 1e-6);
}

TEST_CASE("the fused TransformerEncoderLayer equals the composed one (eval) and both backward passes agree") {
  Generator init(4);
  TransformerEncoderLayer layer(8, 2, 16, 0.1, init);
  for (auto& [n, p] : layer.named_parameters()) p.value().copy_from(random_tensor(p.shape(), 17, -0.5, 0.5));
  layer.eval();
  Tensor xt = random_tensor(Shape{2, 5, 8}, 5);
  Generator g(0);
  Var x1 = Var::parameter(xt.clone()), x2 = Var::parameter(xt.clone());
  Var y1 = layer.forward(x1, g), y2 = layer.forward_composed(x2, g);
  for (int64_t i = 0; i < y1.numel(); ++i) REQUIRE(y1.value()[i] == Approx(y2.value()[i]).margin(1e-13));
  Tensor w = random_tensor(y1.shape(), 6);
  y1.backward(w);
  y2.backward(w);
  for (int64_t i = 0; i < xt.numel(); ++i) REQUIRE(x1.grad()[i] == Approx(x2.grad()[i]).margin(1e-13));
  // In training the fused layer drops with the configured rate: some outputs change.
  layer.train();
  Var yt = layer.forward(x1, g);
  int64_t differ = 0;
  for (int64_t i = 0; i < yt.numel(); ++i) differ += std::abs(yt.value()[i] - y1.value()[i]) > 1e-9;
  CHECK(differ > 0);
}
