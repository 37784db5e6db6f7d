#include "nn/denoiser_config.hpp"

#include "tensor/error.hpp"
#include "tensor/memory_limit.hpp"

DG_NAMESPACE_BEGIN

void DenoiserConfig::validate(const std::string& keys) const {
  // key("heads") names a field as the caller's reader does ("model.heads" in a run configuration).
  const auto key = [&](const char* name) { return (keys.empty() ? std::string("config: ") : std::string()) + keys + name; };
  auto positive = [&](int64_t v, const char* name) { DG_CHECK(v > 0, key(name), " must be > 0, got ", v); };
  positive(motion_dim, "motion_dim");
  positive(audio_dim, "audio_dim");
  DG_CHECK(text_dim >= 0, key("text_dim"), " must be >= 0, got ", text_dim);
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
  DG_CHECK(style_latent > 0 && style_latent < latent_dim, key("style_latent"), " (", style_latent,
           ") must be in (0, ", keys, "latent_dim = ", latent_dim, "); the seed gets the rest");
  DG_CHECK(!styles.empty(), key("styles"), " must not be empty");
  DG_CHECK(latent_dim % 2 == 0, key("latent_dim"), " must be even (sin/cos pairs), got ", latent_dim);
  DG_CHECK(latent_dim % heads == 0, key("latent_dim"), " (", latent_dim, ") must be a multiple of ", keys, "heads (",
           heads, ")");
  DG_CHECK(latent_dim % local_heads == 0 && (latent_dim / local_heads) % 2 == 0, key("latent_dim"), " (", latent_dim,
           ") must split into ", keys, "local_heads (", local_heads, ") heads of even width (rotary)");
  DG_CHECK(n_poses % attention_window == 0, key("n_poses"), " (", n_poses, ") must be a multiple of ", keys,
           "attention_window (", attention_window, ")");
  DG_CHECK(n_seed < n_poses, key("n_seed"), " (", n_seed, ") must be smaller than ", keys, "n_poses (", n_poses, ")");
  DG_CHECK(dropout >= 0 && dropout < 1, key("dropout"), " must be in [0, 1), got ", dropout);
  // Sizes from a file: refuse a model that cannot be held before building it (a typo such as
  // latent_dim: 1000000 would otherwise die in std::bad_alloc, or after a minute of work).
  auto at_most = [&](int64_t v, int64_t max, const char* name) {
    DG_CHECK(v <= max, key(name), " = ", v, " is too large (at most ", max, ")");
  };
  at_most(motion_dim, 1 << 20, "motion_dim");
  at_most(audio_dim, 1 << 20, "audio_dim");
  at_most(text_dim, 1 << 20, "text_dim");
  at_most(n_poses, 1 << 20, "n_poses");
  at_most(latent_dim, 1 << 16, "latent_dim");
  at_most(audio_latent, 1 << 16, "audio_latent");
  at_most(ff_size, 1 << 20, "ff_size");
  at_most(layers, 4096, "layers");
  at_most(heads, latent_dim, "heads");
  at_most(max_timesteps, 1 << 24, "max_timesteps");
  const double L = static_cast<double>(latent_dim);
  const double params = static_cast<double>(layers) * (4 * L * L + 2 * L * static_cast<double>(ff_size)) +
                        static_cast<double>(max_timesteps) * L + 4 * L * L +
                        static_cast<double>(motion_dim + audio_dim + text_dim) * (L + audio_latent);
  // float32 values, gradients and the two AdamW moments.
  const double bytes = params * 4 * sizeof(float);
  check_fits_in_memory(bytes >= 1.8e19 ? UINT64_MAX : static_cast<uint64_t>(bytes),
                       detail::concat("config: the model (latent_dim ", latent_dim, ", ff_size ", ff_size, ", layers ",
                                      layers, ", max_timesteps ", max_timesteps, ", about ", params, " parameters)"));
}

DG_NAMESPACE_END
