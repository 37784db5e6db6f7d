#include "nn/denoiser.hpp"

#include "autograd/ops.hpp"
#include "autograd/ops_attention.hpp"
#include "tensor/packed_accumulate.hpp"

#include <cstring>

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

Var Denoiser::global_condition(const DenoiserInput& in) const {
  const DenoiserConfig& c = config_;
  const int64_t B = in.x_t.dim(0), N = c.n_seed, D = c.motion_dim;
  Tensor style_keep = condition_keep(in.style_keep, B, in.force_mask, "style");
  Tensor seed_keep = condition_keep(in.seed_keep, B, in.force_mask, "seed");
  Var E = mul(embed_style.forward(Var(in.style)), Var(style_keep.reshape(Shape{B, 1})));  // (B, Cs), masked output
  Tensor seed_fm = Tensor::empty(Shape{B, D * N}, "seed_feature_major");        // (B, D·N), index d·N + n
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n)
      for (int64_t d = 0; d < D; ++d) seed_fm[b * D * N + d * N + n] = in.seed[(b * N + n) * D + d] * seed_keep[b];
  Var S = embed_text.forward(Var(seed_fm));                                      // (B, C − Cs)
  return concat({E, S}, 1);                                                      // (B, C)
}

Var Denoiser::forward(const DenoiserInput& in, Generator& gen) const {
  check_input(in);
  const DenoiserConfig& c = config_;
  const int64_t B = in.x_t.dim(0), M = c.n_poses, C = c.latent_dim;

  // 1-4: the global token z (B, C) = concat(E, S) + T
  Var T = embed_timestep.forward(in.t);                                          // (B, C)
  Var z = global_condition(in) + T;                                              // (B, C)

  // 5-7: per-frame fusion concat(z, X, A' + V') -> m (B, M, C)
  Var A = audio_feature_map.forward(Var(in.audio));                              // (B, M, Ca)
  if (text_feature_map) A = A + text_feature_map->forward(Var(in.text));
  Var X = pose_embedding.forward(Var(in.x_t));                                   // (B, M, C)
  Var Z = mul(Var(Tensor::full(Shape{B, M, 1}, 1)), reshape(z, Shape{B, 1, C}));  // (B, M, C)
  Var m = input_process2.forward(concat({Z, X, A}, 2));                          // (B, M, C)
  return forward_from_fusion(z, m, gen);
}

Var Denoiser::forward_from_fusion(const Var& z, const Var& fused, Generator& gen) const {
  const DenoiserConfig& c = config_;
  const int64_t B = fused.dim(0), M = c.n_poses, C = c.latent_dim;
  // 8-9: rotary, cross-local attention
  Var m = rotary(fused, c.local_heads, 0);
  Var h = local_self_attention(m, c.local_heads, c.attention_window, c.dropout, training(), gen);  // (B, M, C)
  if (c.local_residual) h = h + m;

  // 10-11: prepend the token, rotary over 0…M, transformer
  Var s = rotary(concat({reshape(z, Shape{B, 1, C}), h}, 1), c.local_heads, 0);  // (B, M+1, C)
  s = encoder_forward(layers, s, gen);

  // 12: drop the token, project to motion
  return pose_final.forward(narrow(s, 1, 1, M));                                 // (B, M, D)
}

namespace {
// Columns [k0, k0 + width) of the Linear weight W (N, K), packed as a weight of its own.
std::unique_ptr<PackedMatrix> column_block(const Tensor& W, int64_t k0, int64_t width, Precision precision) {
  return std::make_unique<PackedMatrix>(W.data() + k0, W.dim(0), width, W.dim(1), 1, precision);
}
}  // namespace

DenoiserClip::DenoiserClip(const Denoiser& model, const DenoiserInput& in, Precision precision)
    : model_(model), batch_(in.x_t.defined() ? in.x_t.dim(0) : 0) {
  DG_CHECK(!model.training(), "DenoiserClip: the denoiser must be in eval mode");
  model.check_input(in);
  const DenoiserConfig& c = model.config();
  const int64_t C = c.latent_dim;
  NoGradGuard no_grad;
  zc_ = model.global_condition(in).value();                                      // (B, C)
  Var A = model.audio_feature_map.forward(Var(in.audio));                        // (B, M, Ca)
  if (model.text_feature_map) A = A + model.text_feature_map->forward(Var(in.text));
  audio_ = A.value();
  const Tensor& W = model.input_process2.weight.value();                         // (C, 2C + Ca)
  w_z_ = column_block(W, 0, C, precision);
  w_x_ = column_block(W, C, C, precision);
  w_a_ = column_block(W, 2 * C, c.audio_latent, precision);
}

Tensor DenoiserClip::forward(const Tensor& x_t, const std::vector<int64_t>& t) const {
  const DenoiserConfig& c = model_.config();
  const int64_t B = batch_, M = c.n_poses, D = c.motion_dim, C = c.latent_dim, Ca = c.audio_latent;
  DG_CHECK(x_t.defined() && x_t.shape() == Shape({B, M, D}) && static_cast<int64_t>(t.size()) == B,
           "DenoiserClip: x_t must be (", B, ", ", M, ", ", D, ") with ", B, " steps, got ",
           x_t.defined() ? x_t.describe() : std::string("nothing"));
  NoGradGuard no_grad;
  Generator unused;  // eval mode draws nothing
  Var z = Var(zc_) + model_.embed_timestep.forward(t);                            // (B, C)
  Var X = model_.pose_embedding.forward(Var(x_t));                               // (B, M, C)
  Tensor token = Tensor::empty(Shape{B, C}, "token_fusion");                     // (B, C) b + z · W_zᵀ
  gemm_packed(B, z.value().data(), C, *w_z_, model_.input_process2.bias.value().data(), token.data(), C);
  Tensor m = Tensor::empty(Shape{B, M, C}, "fusion");                            // (B, M, C)
  for (int64_t b = 0; b < B; ++b)
    for (int64_t i = 0; i < M; ++i) std::memcpy(m.data() + (b * M + i) * C, token.data() + b * C, sizeof(real) * C);
  gemm_packed_accumulate(B * M, X.value().data(), C, *w_x_, m.data(), C);      // + X · W_xᵀ
  gemm_packed_accumulate(B * M, audio_.data(), Ca, *w_a_, m.data(), C);        // + A · W_aᵀ
  return model_.forward_from_fusion(z, Var(m), unused).value();
}

DG_NAMESPACE_END
