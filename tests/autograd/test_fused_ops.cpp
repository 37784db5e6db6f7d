// The fused transformer-layer kernels (tensor/fused.hpp) against their references. The fused
// ops' gradients by central differences are the linear_dropout_add_layer_norm and
// feed_forward_block rows of the op table (test_op_gradients.cpp).
#include <catch2/catch.hpp>
#include <cmath>

#include "common/random_tensor.hpp"
#include "tensor/activations.hpp"
#include "tensor/fused.hpp"

using namespace dg;
using dgtest::random_uniform;

TEST_CASE("fused ops: gelu_dropout and add_dropout_layernorm kernels match their references") {
  Generator g(3);
  for (bool training : {false, true}) {
    const DropoutMask m = DropoutMask::draw(g, 0.3, training);
    Tensor h = random_uniform(Shape{7, 150}, 1, -4, 4);
    Tensor y1 = Tensor::empty(h.shape()), y2 = Tensor::empty(h.shape());
    gelu_forward(h.data(), y1.data(), h.numel(), m);
    gelu_forward_ref(h.data(), y2.data(), h.numel(), m);
    for (int64_t i = 0; i < h.numel(); ++i) REQUIRE(y1[i] == Approx(y2[i]).margin(1e-15));
    Tensor x = random_uniform(Shape{5, 12}, 2), a = random_uniform(Shape{5, 12}, 3);
    Tensor w = random_uniform(Shape{12}, 4), b = random_uniform(Shape{12}, 5);
    Tensor sum = Tensor::empty(x.shape()), z1 = Tensor::empty(x.shape()), z2 = Tensor::empty(x.shape());
    Tensor mean = Tensor::empty(Shape{5}), rstd = Tensor::empty(Shape{5});
    add_dropout_layernorm_forward(x.data(), a.data(), m, w.data(), b.data(), sum.data(), z1.data(), mean.data(),
                                  rstd.data(), 5, 12, 1e-5);
    add_dropout_layernorm_forward_ref(x.data(), a.data(), m, w.data(), b.data(), z2.data(), 5, 12, 1e-5);
    for (int64_t i = 0; i < x.numel(); ++i) REQUIRE(z1[i] == Approx(z2[i]).margin(1e-12));
  }
}
