#include "nn/denoiser.hpp"

#include "autograd/ops.hpp"
#include "autograd/ops_attention.hpp"

DG_NAMESPACE_BEGIN

namespace {
const DenoiserConfig& validated(const DenoiserConfig& c) {
  c.validate();
  return c;
}

// keep (B,): all zeros under force_mask, else the given mask, else all ones.
Tensor condition_keep(const Tensor& given, int64_t B, bool force_mask, const char* what) {
  Tensor keep = Tensor::full(Shape{B}, 1, std::string(what) + "_keep");  // (B,)
  if (force_mask) keep.fill(0);
  else if (given.defined()) keep.copy_from(given);  // (B,), as check_denoiser_input made sure
  return keep;
}
}  // namespace

Denoiser::Denoiser(const DenoiserConfig& config, Generator& init)
    : embed_timestep(validated(config).latent_dim, config.max_timesteps, init),
      embed_style(config.style_dim(), config.style_latent, init),
      embed_text(config.n_seed * config.motion_dim, config.seed_latent(), init),
      audio_feature_map(config.audio_dim, config.audio_latent, init),
      pose_embedding(config.motion_dim, config.latent_dim, init),
      input_process2(2 * config.latent_dim + config.audio_latent, config.latent_dim, init),
      pose_final(config.latent_dim, config.motion_dim, init),
      config_(config) {
  register_module("embed_timestep", embed_timestep);
  register_module("embed_style", embed_style);
  register_module("embed_text", embed_text);
  register_module("WavEncoder.audio_feature_map", audio_feature_map);
  if (config.has_text()) {
    text_feature_map = std::make_unique<Linear>(config.text_dim, config.audio_latent, init);
    register_module("text_linear_encoder.text_feature_map", *text_feature_map);
  }
  register_module("input_process.poseEmbedding", pose_embedding);
  register_module("input_process2", input_process2);
  for (int64_t i = 0; i < config.layers; ++i) {
    layers.push_back(std::make_unique<TransformerEncoderLayer>(config.latent_dim, config.heads, config.ff_size,
                                                               config.dropout, init));
    register_module("seqTransEncoder.layers." + std::to_string(i), *layers.back());
  }
  register_module("output_process.poseFinal", pose_final);
}

void check_denoiser_input(const DenoiserConfig& c, const DenoiserInput& in, const Tensor& target) {
  const int64_t B = in.x_t.defined() && in.x_t.ndim() == 3 ? in.x_t.dim(0) : -1;
  DG_CHECK(B > 0, "denoiser input x_t must be (B, M, D) with B > 0, got ",
           in.x_t.defined() ? in.x_t.shape().str() : std::string("nothing"));
  std::string bad;
  auto expect = [&](const Tensor& t, const char* name, const Shape& want) {
    if (!t.defined()) bad += std::string("\n  ") + name + ": missing, expected " + want.str();
    else if (t.shape() != want) bad += std::string("\n  ") + name + ": got " + t.shape().str() + ", expected " + want.str();
  };
  expect(in.x_t, "x_t", Shape{B, c.n_poses, c.motion_dim});
  if (static_cast<int64_t>(in.t.size()) != B)
    bad += "\n  t: got " + std::to_string(in.t.size()) + " steps, expected " + std::to_string(B);
  expect(in.style, "style", Shape{B, c.style_dim()});
  expect(in.seed, "seed", Shape{B, c.n_seed, c.motion_dim});
  expect(in.audio, "audio", Shape{B, c.n_poses, c.audio_dim});
  if (c.has_text()) expect(in.text, "text", Shape{B, c.n_poses, c.text_dim});
  else if (in.text.defined()) bad += "\n  text: given, but the model has no text path";
  if (in.style_keep.defined()) expect(in.style_keep, "style_keep", Shape{B});
  if (in.seed_keep.defined()) expect(in.seed_keep, "seed_keep", Shape{B});
  if (target.defined()) expect(target, "target", Shape{B, c.n_poses, c.motion_dim});
  DG_CHECK(bad.empty(), "denoiser inputs do not fit the model:", bad);
}

void Denoiser::check_input(const DenoiserInput& in) const { check_denoiser_input(config_, in); }

Var Denoiser::forward(const DenoiserInput& in, Generator& gen) const {
  check_input(in);
  const DenoiserConfig& c = config_;
  const int64_t B = in.x_t.dim(0), M = c.n_poses, N = c.n_seed, D = c.motion_dim, C = c.latent_dim;
  Tensor style_keep = condition_keep(in.style_keep, B, in.force_mask, "style");
  Tensor seed_keep = condition_keep(in.seed_keep, B, in.force_mask, "seed");

  // 1-4: the global token z (B, C) = concat(E, S) + T
  Var T = embed_timestep.forward(in.t);                                          // (B, C)
  Var E = mul(embed_style.forward(Var(in.style)), Var(style_keep.reshape(Shape{B, 1})));  // (B, Cs), masked output
  Tensor seed_fm = Tensor::empty(Shape{B, D * N}, "seed_feature_major");        // (B, D·N), index d·N + n
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n)
      for (int64_t d = 0; d < D; ++d) seed_fm[b * D * N + d * N + n] = in.seed[(b * N + n) * D + d] * seed_keep[b];
  Var S = embed_text.forward(Var(seed_fm));                                      // (B, C − Cs)
  Var z = concat({E, S}, 1) + T;                                                 // (B, C)

  // 5-7: per-frame fusion concat(z, X, A' + V') -> m (B, M, C)
  Var A = audio_feature_map.forward(Var(in.audio));                              // (B, M, Ca)
  if (text_feature_map) A = A + text_feature_map->forward(Var(in.text));
  Var X = pose_embedding.forward(Var(in.x_t));                                   // (B, M, C)
  Var Z = mul(Var(Tensor::full(Shape{B, M, 1}, 1)), reshape(z, Shape{B, 1, C}));  // (B, M, C)
  Var m = input_process2.forward(concat({Z, X, A}, 2));                          // (B, M, C)

  // 8-9: rotary, cross-local attention
  m = rotary(m, c.local_heads, 0);
  Var h = local_self_attention(m, c.local_heads, c.attention_window, c.dropout, training(), gen);  // (B, M, C)
  if (c.local_residual) h = h + m;

  // 10-11: prepend the token, rotary over 0…M, transformer
  Var s = rotary(concat({reshape(z, Shape{B, 1, C}), h}, 1), c.local_heads, 0);  // (B, M+1, C)
  s = encoder_forward(layers, s, gen);

  // 12: drop the token, project to motion
  return pose_final.forward(narrow(s, 1, 1, M));                                 // (B, M, D)
}

DG_NAMESPACE_END
