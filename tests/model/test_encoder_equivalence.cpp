// The encoder layer's copies agree in float32, the precision users train and sample in (the
// double-precision gradient checks in tests/nn cannot see float rounding or vectorised erf):
//   TransformerEncoderLayer::forward_composed  the definition, from gradient-checked primitives
//   TransformerEncoderLayer::forward           the fused training layer
//   encoder_forward's inference kernel         one parallel region for the stack (eval only)
// In training mode the composed and the fused layer draw the same dropout masks (both key
// DropoutMask from the generator in the same order), so they must agree there too, gradients
// included.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "autograd/ops.hpp"
#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include "nn/transformer.hpp"

using namespace dg;
using dgtest::max_abs_diff;

namespace {
double max_abs(const Tensor& t) {
  double m = 0;
  for (int64_t i = 0; i < t.numel(); ++i) m = std::max(m, std::abs(double(t[i])));
  return m;
}
}  // namespace

TEST_CASE("encoder layer in float32: fused = composed, in eval and in training with the same dropout masks") {
  Generator init(3);
  TransformerEncoderLayer layer(32, 4, 64, 0.1, init);
  const Tensor x = dgtest::random_normal(Shape{2, 12, 32}, 4);       // (B, L, C)
  const Tensor w = dgtest::random_normal(Shape{2, 12, 32}, 5);       // weights of the scalar loss
  for (const bool training : {false, true}) {
    INFO((training ? "training" : "eval"));
    layer.train(training);
    Var xa(x, true), xb(x, true);
    Generator ga(9), gb(9);
    layer.zero_grad();
    Var ya = layer.forward_composed(xa, ga);
    sum(ya * Var(w)).backward();
    std::vector<Tensor> composed_grads;
    for (auto& [name, p] : layer.named_parameters()) composed_grads.push_back(p.grad().clone());
    layer.zero_grad();
    Var yb = layer.forward(xb, gb);
    sum(yb * Var(w)).backward();
    CHECK(ga.offset() == gb.offset());  // the same draws
    CHECK(max_abs_diff(ya.value(), yb.value()) <= 1e-5 * std::max(1.0, max_abs(ya.value())));
    CHECK(max_abs_diff(xa.grad(), xb.grad()) <= 1e-5 * std::max(1.0, max_abs(xa.grad())));
    size_t i = 0;
    for (auto& [name, p] : layer.named_parameters()) {
      INFO(name);
      CHECK(max_abs_diff(composed_grads[i], p.grad()) <= 2e-5 * std::max(1.0, max_abs(composed_grads[i])));
      ++i;
    }
    if (training) {
      // Dropout really acted: eval gives another output.
      layer.eval();
      NoGradGuard ng;
      Generator ge(9);
      CHECK(max_abs_diff(layer.forward(Var(x), ge).value(), yb.value()) > 1e-2);
    }
  }
}

TEST_CASE("encoder stack in float32: the inference kernel = the fused layers = the composed layers (eval)") {
  Generator init(6);
  std::vector<std::unique_ptr<TransformerEncoderLayer>> layers;
  for (int l = 0; l < 3; ++l) {
    layers.push_back(std::make_unique<TransformerEncoderLayer>(32, 4, 64, 0.1, init));
    layers.back()->eval();
    layers.back()->pack_weights();  // what the sampler does; the kernel needs packed weights
    EncoderLayerWeights w;
    REQUIRE(layers.back()->inference_weights(w));  // so encoder_forward takes the kernel
  }
  for (const int64_t B : {1, 3}) {
    INFO("batch " << B);
    const Tensor x = dgtest::random_normal(Shape{B, 23, 32}, 7);  // (B, L, C)
    NoGradGuard ng;
    Generator g(1);
    Var composed(x), fused(x);
    for (const auto& layer : layers) {
      composed = layer->forward_composed(composed, g);
      fused = layer->forward(fused, g);
    }
    const Tensor kernel = encoder_forward(layers, Var(x), g).value();
    const double scale = std::max(1.0, max_abs(composed.value()));
    CHECK(max_abs_diff(composed.value(), fused.value()) <= 1e-5 * scale);
    CHECK(max_abs_diff(composed.value(), kernel) <= 1e-5 * scale);
    CHECK(max_abs_diff(fused.value(), kernel) <= 1e-5 * scale);
  }
}
