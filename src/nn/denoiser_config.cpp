#include "nn/denoiser_config.hpp"

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

void DenoiserConfig::validate() const {
  auto positive = [](int64_t v, const char* name) { DG_CHECK(v > 0, "config: ", name, " must be > 0, got ", v); };
  positive(motion_dim, "motion_dim");
  positive(audio_dim, "audio_dim");
  DG_CHECK(text_dim >= 0, "config: text_dim must be >= 0, got ", text_dim);
  positive(n_poses, "n_poses");
  positive(n_seed, "n_seed");
  positive(latent_dim, "latent_dim");
  positive(audio_latent, "audio_latent");
  positive(layers, "layers");
  positive(heads, "heads");
  positive(ff_size, "ff_size");
  positive(local_heads, "local_heads");
  positive(attention_window, "attention_window");
  positive(max_timesteps, "max_timesteps");
  DG_CHECK(style_latent > 0 && style_latent < latent_dim, "config: style_latent must be in (0, latent_dim = ",
           latent_dim, "), got ", style_latent);
  DG_CHECK(!styles.empty(), "config: styles must not be empty");
  DG_CHECK(latent_dim % 2 == 0, "config: latent_dim must be even (sin/cos pairs), got ", latent_dim);
  DG_CHECK(latent_dim % heads == 0, "config: latent_dim ", latent_dim, " is not a multiple of heads ", heads);
  DG_CHECK(latent_dim % local_heads == 0 && (latent_dim / local_heads) % 2 == 0, "config: latent_dim ", latent_dim,
           " must split into local_heads = ", local_heads, " heads of even width");
  DG_CHECK(n_poses % attention_window == 0, "config: n_poses = ", n_poses,
           " must be a multiple of attention_window = ", attention_window);
  DG_CHECK(dropout >= 0 && dropout < 1, "config: dropout must be in [0, 1), got ", dropout);
  DG_CHECK(cond_mask_prob >= 0 && cond_mask_prob <= 1, "config: cond_mask_prob must be in [0, 1], got ",
           cond_mask_prob);
}

DG_NAMESPACE_END
