// Small denoiser configurations shared by the test areas (same code as the full model, other sizes).
#pragma once
#include "common/random_tensor.hpp"
#include "nn/denoiser.hpp"

namespace dgtest {

// Small enough for central-difference checks of every parameter:
// D = 13, latent 16, 2 layers, M = 22, N = 2. text_dim 0 = DSG, > 0 = with the text path.
inline dg::DenoiserConfig gradcheck_config(int64_t text_dim) {
  dg::DenoiserConfig c;
  c.motion_dim = 13;
  c.latent_dim = 16;
  c.style_latent = 4;
  c.audio_dim = 7;
  c.audio_latent = 4;
  c.text_dim = text_dim;
  c.layers = 2;
  c.n_poses = 22;
  c.n_seed = 2;
  c.heads = 2;
  c.local_heads = 2;
  c.ff_size = 32;
  return c;
}

// Small enough to train for a few hundred steps inside a test: D = 12, latent 32, M = 22, N = 2,
// three styles, dropout 0.1.
inline dg::DenoiserConfig trainable_config() {
  dg::DenoiserConfig c;
  c.motion_dim = 12;
  c.audio_dim = 5;
  c.n_poses = 22;
  c.n_seed = 2;
  c.latent_dim = 32;
  c.style_latent = 8;
  c.audio_latent = 8;
  c.layers = 2;
  c.heads = 2;
  c.ff_size = 64;
  c.local_heads = 4;
  c.dropout = 0.1;
  c.styles = {"A", "B", "C"};
  return c;
}

// The real clip layout (88 frames, 8 seed frames) at small widths, for sampling tests: one
// layer of width 32. The caller sets the motion and audio widths (and styles, dropout).
inline dg::DenoiserConfig small_clip_config(int64_t motion_dim, int64_t audio_dim) {
  dg::DenoiserConfig c;
  c.motion_dim = motion_dim;
  c.audio_dim = audio_dim;
  c.latent_dim = 32;
  c.style_latent = 8;
  c.audio_latent = 8;
  c.layers = 1;
  c.heads = 2;
  c.ff_size = 64;
  c.local_heads = 4;
  return c;
}

// B samples of denoiser input: normal x_t, seed, speech (and text), one-hot styles cycling
// from index 1, timesteps spread over 0…999.
inline dg::DenoiserInput random_input(const dg::DenoiserConfig& c, int64_t B, uint64_t seed) {
  using dg::Shape;
  dg::DenoiserInput in;
  in.x_t = random_normal(Shape{B, c.n_poses, c.motion_dim}, seed);
  for (int64_t b = 0; b < B; ++b) in.t.push_back((b * 617 + 3) % 1000);
  in.style = dg::Tensor::zeros(Shape{B, c.style_dim()});
  for (int64_t b = 0; b < B; ++b) in.style[b * c.style_dim() + (b + 1) % c.style_dim()] = 1;
  in.seed = random_normal(Shape{B, c.n_seed, c.motion_dim}, seed + 1);
  in.audio = random_normal(Shape{B, c.n_poses, c.audio_dim}, seed + 2);
  if (c.has_text()) in.text = random_normal(Shape{B, c.n_poses, c.text_dim}, seed + 3);
  return in;
}

}  // namespace dgtest
