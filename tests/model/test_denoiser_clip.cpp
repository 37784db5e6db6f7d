// DenoiserClip: the sampler's per-clip forward (the condition's embeddings once, input_process2
// split into its column blocks) must give Denoiser::forward's eval output bit for bit, in
// float32 and in bf16, at batch 1 and 2, with text, masks and the local residual.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/random_tensor.hpp"
#include "common/skip_bf16.hpp"
#include "common/tensor_compare.hpp"
#include "common/test_configs.hpp"
#include "nn/denoiser.hpp"

using namespace dg;
using dgtest::max_abs_diff;

namespace {
DenoiserConfig clip_test_config(int64_t text_dim, bool local_residual) {
  DenoiserConfig c = dgtest::trainable_config();
  c.text_dim = text_dim;
  c.local_residual = local_residual;
  return c;
}

// The plain eval forward and the clip's forward of the same input, at three timesteps.
struct Pair {
  Tensor plain, clip;
};
std::vector<Pair> both_paths(const Denoiser& model, DenoiserInput in, Precision precision) {
  model.pack_weights(precision);
  DenoiserClip clip(model, in, precision);
  Generator g(0);
  std::vector<Pair> out;
  for (int64_t t : {999, 417, 0}) {
    std::fill(in.t.begin(), in.t.end(), t);
    NoGradGuard ng;
    out.push_back({model.forward(in, g).value(), clip.forward(in.x_t, in.t)});
  }
  return out;
}
}  // namespace

TEST_CASE("DenoiserClip equals the eval forward in float32, batch 1 and 2, text, masks") {
  for (int64_t text : {0, 6})
    for (bool residual : {false, true})
      for (int64_t B : {1, 2}) {
        const DenoiserConfig c = clip_test_config(text, residual);
        Generator init(5);
        Denoiser model(c, init);
        model.eval();
        DenoiserInput in = dgtest::random_input(c, B, 11);
        if (B == 2) {  // the guidance pair: row 1 drops style and seed
          in.style_keep = Tensor::full(Shape{B}, 1);
          in.seed_keep = Tensor::full(Shape{B}, 1);
          in.style_keep[1] = 0;
          in.seed_keep[1] = 0;
        }
        INFO("text " << text << " residual " << residual << " B " << B);
        {  // weights not packed: Linear packs per call, DenoiserClip its column blocks
          REQUIRE(model.packed_weights() == 0);
          DenoiserClip clip(model, in, Precision::Float32);
          NoGradGuard ng;
          Generator g(0);
          const Tensor plain = model.forward(in, g).value();
          CHECK(max_abs_diff(clip.forward(in.x_t, in.t), plain) == 0);
        }
        for (const Pair& p : both_paths(model, in, Precision::Float32)) CHECK(max_abs_diff(p.clip, p.plain) == 0);
      }
}

TEST_CASE("DenoiserClip equals the eval forward in bf16 bit for bit") {
  SKIP_WITHOUT_BF16();
  for (int64_t B : {1, 2}) {
    const DenoiserConfig c = clip_test_config(6, false);
    Generator init(5);
    Denoiser model(c, init);
    model.eval();
    const DenoiserInput in = dgtest::random_input(c, B, 11);
    const std::vector<Pair> f32 = both_paths(model, in, Precision::Float32);
    const std::vector<Pair> bf16 = both_paths(model, in, Precision::BF16);
    for (size_t i = 0; i < bf16.size(); ++i) {
      REQUIRE(max_abs_diff(bf16[i].plain, f32[i].plain) > 0);  // the products did run in bf16
      CHECK(max_abs_diff(bf16[i].clip, bf16[i].plain) == 0);
    }
  }
}
