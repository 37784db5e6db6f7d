// The inference path: weights packed once, the encoder stack in one fused kernel. It must give
// the eval forward of the layer-by-layer path, and a pack must never outlive a write.
#include <catch2/catch.hpp>

#include "common/tensor_compare.hpp"

#include "common/random_tensor.hpp"
#include "common/test_configs.hpp"
#include "nn/adamw.hpp"
#include "nn/denoiser.hpp"
#include "nn/transformer.hpp"
#include "nn/encoder_inference.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_uniform;

namespace {

std::vector<std::unique_ptr<TransformerEncoderLayer>> random_stack(int n, int64_t C, int64_t H, int64_t F) {
  Generator init(9);
  std::vector<std::unique_ptr<TransformerEncoderLayer>> layers;
  for (int i = 0; i < n; ++i) {
    layers.push_back(std::make_unique<TransformerEncoderLayer>(C, H, F, 0.1, init));
    uint64_t seed = 100 + 10 * i;
    for (auto& [name, p] : layers.back()->named_parameters()) p.value().copy_from(random_uniform(p.shape(), seed++, -0.4, 0.4));
    layers.back()->eval();
  }
  return layers;
}
}  // namespace

TEST_CASE("encoder_inference kernel matches the composed layers, rows split across batch elements") {
  // B·L = 3·7 = 21 rows: at 2 threads one thread's rows start inside the second batch element.
  const EncoderShape s{3, 7, 12, 3, 20};
  auto layers = random_stack(3, s.width, s.heads, s.ff);
  std::vector<EncoderLayerWeights> w(layers.size());
  for (auto& l : layers) l->pack_weights();
  for (size_t i = 0; i < layers.size(); ++i) REQUIRE(layers[i]->inference_weights(w[i]));
  const Tensor x0 = random_uniform(Shape{s.batch * s.len, s.width}, 1);
  Tensor x = x0.clone();
  encoder_inference(s, w, x.data());
  Var r(x0.reshape(Shape{s.batch, s.len, s.width}));  // (B, L, C)
  {
    NoGradGuard ng;
    Generator g(0);
    for (const auto& l : layers) r = l->forward_composed(r, g);
  }
  CHECK(max_abs_diff(x, r.value()) < 1e-12);
  CHECK(max_abs_diff(x, x0) > 0.1);  // the layers did something
  // Same input, same bits, whatever the heap hands out for the scratch buffers.
  int differ = 0;
  for (int rep = 0; rep < 200; ++rep) {
    std::vector<real> junk(static_cast<size_t>(rep % 7 + 1));  // shifts the next allocations
    Tensor again = x0.clone();
    encoder_inference(s, w, again.data());
    differ += again.to_vector() != x.to_vector();
  }
  CHECK(differ == 0);
}

TEST_CASE("encoder_inference refuses layers whose weights are not packed") {
  const EncoderShape s{1, 4, 8, 2, 16};
  auto layers = random_stack(1, s.width, s.heads, s.ff);
  EncoderLayerWeights w{};
  CHECK_FALSE(layers[0]->inference_weights(w));
  Tensor x = random_uniform(Shape{4, 8}, 2);
  CHECK_THROWS_WITH(encoder_inference(s, {w}, x.data()), Catch::Contains("layer 0 lacks packed weights"));
}

TEST_CASE("encoder_forward takes the fused kernel only without a graph, and agrees with the layers") {
  auto layers = random_stack(2, 8, 2, 16);
  const Tensor xt = random_uniform(Shape{2, 5, 8}, 5);
  Generator g(0);
  Var slow = encoder_forward(layers, Var(xt), g);  // not packed: layer by layer
  for (auto& l : layers) l->pack_weights();
  Var fast;
  {
    NoGradGuard ng;
    fast = encoder_forward(layers, Var(xt), g);
  }
  CHECK(max_abs_diff(fast.value(), slow.value()) < 1e-12);
  // With gradients on, the packed layers still build a graph (the layer-by-layer path).
  Var x = Var::parameter(xt.clone());
  Var y = encoder_forward(layers, x, g);
  CHECK(max_abs_diff(y.value(), slow.value()) < 1e-12);
  y.backward(Tensor::full(y.shape(), 1));
  double g2 = 0;
  for (int64_t i = 0; i < x.grad().numel(); ++i) g2 += x.grad()[i] * x.grad()[i];
  CHECK(g2 > 0);
}

TEST_CASE("the packed denoiser's eval forward equals the unpacked one, and writes drop the packs") {
  const DenoiserConfig c = dgtest::gradcheck_config(5);
  Generator init(3);
  Denoiser model(c, init);
  model.eval();
  const DenoiserInput in = dgtest::random_input(c, 2, 1);
  Generator g(0);
  NoGradGuard ng;
  const Tensor plain = model.forward(in, g).value();
  int64_t matrices = 0;
  for (auto& [n, p] : model.named_parameters()) matrices += p.ndim() == 2;
  CHECK(model.pack_weights() > 0);
  CHECK(model.packed_weights() == matrices);
  const Tensor packed = model.forward(in, g).value();
  CHECK(max_abs_diff(packed, plain) < 1e-12);
  CHECK(model.packed_weights() == matrices);  // a forward only reads the weights
  // Any mutable access drops that weight's pack; the next forward sees the new value.
  Var w = model.parameter("output_process.poseFinal.weight");
  w.value().data()[0] += 1;
  CHECK(model.packed_weights() == matrices - 1);
  const Tensor changed = model.forward(in, g).value();
  CHECK(max_abs_diff(changed, plain) > 1e-3);
  model.pack_weights();
  CHECK(max_abs_diff(model.forward(in, g).value(), changed) < 1e-12);
  // An optimizer step writes every parameter.
  for (auto& [n, p] : model.named_parameters()) p.grad() = Tensor::full(p.shape(), 1);
  AdamW opt(model.named_parameters(), AdamWOptions{});
  opt.step();
  CHECK(model.packed_weights() == 0);
}
