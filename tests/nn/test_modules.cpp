// Modules: names, initialisation, and parameter gradients by central differences (double).
#include <catch2/catch.hpp>
#include <set>

#include "autograd/ops.hpp"
#include "common/gradcheck.hpp"
#include "nn/denoiser.hpp"
#include "nn/transformer.hpp"
#include "common/test_configs.hpp"

using namespace dg;
using dgtest::random_uniform;

namespace {

DenoiserInput tiny_input(const DenoiserConfig& c, int64_t B) {
  DenoiserInput in;
  in.x_t = random_uniform(Shape{B, c.n_poses, c.motion_dim}, 21);
  in.t = {7, 931, 0, 4999};
  in.t.resize(B);
  in.style = Tensor::zeros(Shape{B, c.style_dim()});
  for (int64_t b = 0; b < B; ++b) in.style[b * c.style_dim() + b % c.style_dim()] = 1;
  in.seed = random_uniform(Shape{B, c.n_seed, c.motion_dim}, 22);
  in.audio = random_uniform(Shape{B, c.n_poses, c.audio_dim}, 23);
  if (c.has_text()) in.text = random_uniform(Shape{B, c.n_poses, c.text_dim}, 24);
  return in;
}
}  // namespace

TEST_CASE("Linear and LayerNorm: PyTorch names, shapes, initialisation and gradients") {
  Generator init(1);
  Linear lin(5, 3, init);
  auto np = lin.named_parameters();
  REQUIRE(np.size() == 2);
  CHECK(np[0].first == "weight");
  CHECK(np[0].second.shape() == Shape{3, 5});
  CHECK(np[1].first == "bias");
  const double bound = 1 / std::sqrt(5.0);
  for (int64_t i = 0; i < 15; ++i) CHECK(std::abs(lin.weight.value()[i]) <= bound);
  for (int64_t i = 0; i < 3; ++i) CHECK(std::abs(lin.bias.value()[i]) <= bound);
  Tensor x = random_uniform(Shape{2, 4, 5}, 2);
  CHECK_GRADIENTS(lin.named_parameters(), [&] { return lin.forward(Var(x)); }, 1e-6);

  LayerNorm ln(6);
  for (int64_t i = 0; i < 6; ++i) {
    CHECK(ln.weight.value()[i] == 1);
    CHECK(ln.bias.value()[i] == 0);
  }
  for (auto& [n, p] : ln.named_parameters()) {
    Tensor r = random_uniform(p.shape(), 9);
    p.value().copy_from(r);
  }
  Tensor y = random_uniform(Shape{3, 6}, 4);
  CHECK_GRADIENTS(ln.named_parameters(), [&] { return ln.forward(Var(y)); }, 1e-6);
}

TEST_CASE("MultiheadAttention: packed in_proj, xavier init, zero biases, gradients") {
  Generator init(2);
  MultiheadAttention mha(8, 2, 0.1, init);
  std::vector<std::string> names;
  for (auto& [n, p] : mha.named_parameters()) names.push_back(n);
  CHECK(names == std::vector<std::string>{"in_proj_weight", "in_proj_bias", "out_proj.weight", "out_proj.bias"});
  CHECK(mha.in_proj_weight.shape() == Shape{24, 8});
  const double xb = std::sqrt(6.0 / 32);
  for (int64_t i = 0; i < 24 * 8; ++i) CHECK(std::abs(mha.in_proj_weight.value()[i]) <= xb);
  for (int64_t i = 0; i < 24; ++i) CHECK(mha.in_proj_bias.value()[i] == 0);
  for (int64_t i = 0; i < 8; ++i) CHECK(mha.out_proj.bias.value()[i] == 0);
  // Non-zero biases so their gradients are exercised in a generic point.
  mha.in_proj_bias.value().copy_from(random_uniform(Shape{24}, 5));
  Tensor x = random_uniform(Shape{2, 5, 8}, 6);
  for (bool training : {false, true}) {
    INFO("training " << training);
    mha.train(training);
    CHECK_GRADIENTS(mha.named_parameters(), [&] { Generator g(1); return mha.forward(Var(x), g); }, 1e-6);
  }
}

TEST_CASE("TransformerEncoderLayer: torch names and gradients with dropout on") {
  Generator init(3);
  TransformerEncoderLayer layer(8, 2, 12, 0.2, init);
  std::set<std::string> names;
  for (auto& [n, p] : layer.named_parameters()) names.insert(n);
  CHECK(names == std::set<std::string>{"self_attn.in_proj_weight", "self_attn.in_proj_bias",
                                       "self_attn.out_proj.weight", "self_attn.out_proj.bias", "linear1.weight",
                                       "linear1.bias", "linear2.weight", "linear2.bias", "norm1.weight",
                                       "norm1.bias", "norm2.weight", "norm2.bias"});
  for (auto& [n, p] : layer.named_parameters()) p.value().copy_from(random_uniform(p.shape(), 31, -0.5, 0.5));
  Tensor x = random_uniform(Shape{2, 4, 8}, 7);
  for (bool training : {true, false}) {
    INFO("training " << training);
    layer.train(training);
    CHECK_GRADIENTS(layer.named_parameters(), [&] { Generator g(5); return layer.forward(Var(x), g); }, 1e-6);
  }
}

TEST_CASE("TimestepEmbedder: interleaved sin/cos table and gradients") {
  Tensor pe = sinusoidal_table(10, 8);
  CHECK(pe[3 * 8 + 0] == Approx(std::sin(3.0)).epsilon(1e-14));
  CHECK(pe[3 * 8 + 1] == Approx(std::cos(3.0)).epsilon(1e-14));
  const double w1 = std::exp(-std::log(10000.0) * 2 / 8);
  CHECK(pe[3 * 8 + 2] == Approx(std::sin(3 * w1)).epsilon(1e-14));
  CHECK(pe[3 * 8 + 3] == Approx(std::cos(3 * w1)).epsilon(1e-14));
  Generator init(4);
  TimestepEmbedder te(8, 100, init);
  CHECK(te.named_parameters()[0].first == "time_embed.0.weight");
  CHECK(te.named_parameters()[2].first == "time_embed.2.weight");
  CHECK_GRADIENTS(te.named_parameters(), [&] { return te.forward({0, 5, 99}); }, 1e-6);
  CHECK_THROWS_WITH(te.forward({100}), Catch::Contains("outside [0, 100)"));
}

TEST_CASE("Denoiser at a tiny configuration: every parameter gradient, training mode, with text") {
  const DenoiserConfig c = dgtest::gradcheck_config(5);
  Generator init(5);
  Denoiser model(c, init);
  model.train();
  DenoiserInput in = tiny_input(c, 3);
  in.style_keep = Tensor::from(Shape{3}, {1, 0, 1});  // condition dropout as the trainer draws it
  in.seed_keep = Tensor::from(Shape{3}, {0, 1, 1});
  // Dropout on; the generator restarts for each evaluation.
  CHECK_GRADIENTS(model.named_parameters(), [&] { Generator g(77); return model.forward(in, g); }, 1e-6, {.max_per_var = 24});
}

TEST_CASE("Denoiser at a tiny configuration: eval, explicit masks and force_mask, without text") {
  const DenoiserConfig c = dgtest::gradcheck_config(0);
  Generator init(6);
  Denoiser model(c, init);
  model.eval();
  DenoiserInput in = tiny_input(c, 2);
  in.style_keep = Tensor::from(Shape{2}, {1, 0});
  in.seed_keep = Tensor::from(Shape{2}, {0, 1});
  CHECK_GRADIENTS(model.named_parameters(), [&] { Generator g(1); return model.forward(in, g); }, 1e-6, {.max_per_var = 24});
  in.force_mask = true;
  Generator g(1);
  Var x0 = model.forward(in, g);
  // force_mask: the style layer gets no gradient through the masked output.
  model.zero_grad();
  sum(x0).backward();
  const Tensor& gw = model.embed_style.weight.grad();
  double s = 0;
  for (int64_t i = 0; gw.defined() && i < gw.numel(); ++i) s += std::abs(gw[i]);
  CHECK(s == 0);
}

TEST_CASE("Denoiser: a dropped seed equals a zero seed, a dropped style equals zero emotion output") {
  const DenoiserConfig c = dgtest::gradcheck_config(0);
  Generator init(8);
  Denoiser model(c, init);
  model.eval();
  DenoiserInput in = tiny_input(c, 2);
  DenoiserInput dropped = in;
  dropped.seed_keep = Tensor::from(Shape{2}, {0, 0});
  DenoiserInput zero_seed = in;
  zero_seed.seed = Tensor::zeros(in.seed.shape());
  Generator g(0);
  NoGradGuard ng;
  const Tensor a = model.forward(dropped, g).value(), b = model.forward(zero_seed, g).value();
  for (int64_t i = 0; i < a.numel(); ++i) REQUIRE(a[i] == b[i]);
  DenoiserInput both = in;
  both.style_keep = Tensor::from(Shape{2}, {0, 0});
  both.seed_keep = Tensor::from(Shape{2}, {0, 0});
  DenoiserInput forced = in;
  forced.force_mask = true;
  const Tensor x = model.forward(both, g).value(), y = model.forward(forced, g).value();
  for (int64_t i = 0; i < x.numel(); ++i) REQUIRE(x[i] == y[i]);
}

TEST_CASE("Denoiser rejects inputs that do not fit, naming each") {
  const DenoiserConfig c = dgtest::gradcheck_config(5);
  Generator init(9);
  Denoiser model(c, init);
  DenoiserInput in = tiny_input(c, 2);
  in.audio = random_uniform(Shape{2, c.n_poses, c.audio_dim + 1}, 1);
  in.text = Tensor();
  Generator g(0);
  try {
    model.forward(in, g);
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("audio: got (2, 22, 8), expected (2, 22, 7)"));
    CHECK_THAT(m, Catch::Contains("text: missing"));
  }
  DenoiserConfig bad = c;
  bad.n_poses = 20;
  CHECK_THROWS_WITH(Denoiser(bad, init), Catch::Contains("multiple of attention_window"));
}
