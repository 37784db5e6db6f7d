// The fused transformer layer against the composed one. The fused kernels and ops:
// tests/autograd/test_fused_ops.cpp and the op table.
#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "autograd/ops.hpp"
#include "nn/transformer.hpp"

using namespace dg;
using dgtest::random_uniform;

TEST_CASE("the fused TransformerEncoderLayer equals the composed one (eval) and both backward passes agree") {
  Generator init(4);
  TransformerEncoderLayer layer(8, 2, 16, 0.1, init);
  for (auto& [n, p] : layer.named_parameters()) p.value().copy_from(random_uniform(p.shape(), 17, -0.5, 0.5));
  layer.eval();
  Tensor xt = random_uniform(Shape{2, 5, 8}, 5);
  Generator g(0);
  Var x1 = Var::parameter(xt.clone()), x2 = Var::parameter(xt.clone());
  Var y1 = layer.forward(x1, g), y2 = layer.forward_composed(x2, g);
  for (int64_t i = 0; i < y1.numel(); ++i) REQUIRE(y1.value()[i] == Approx(y2.value()[i]).margin(1e-13));
  Tensor w = random_uniform(y1.shape(), 6);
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
