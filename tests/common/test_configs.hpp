// Small denoiser configurations shared by the test areas (same code as the full model, other sizes).
#pragma once
#include "nn/denoiser_config.hpp"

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

}  // namespace dgtest
