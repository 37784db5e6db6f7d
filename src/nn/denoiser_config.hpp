// The sizes of the denoiser (SPEC §1). Defaults are the published DSG/DeepGesture values; tests
// and the quick start use smaller ones with the same code. Stored in checkpoints as JSON (§8).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct DenoiserConfig {
  int64_t motion_dim = 1141;  // D: motion features per frame
  int64_t audio_dim = 1024;   // A: speech features per frame (WavLM-Large; 81 for the built-in feature)
  int64_t text_dim = 0;       // V: 0 = no text path (DSG); 300 = fastText (DeepGesture)
  int64_t n_poses = 88;       // M: frames per window (a multiple of attention_window)
  int64_t n_seed = 8;         // N: seed frames
  int64_t latent_dim = 256;   // C: transformer width
  int64_t style_latent = 64;  // width of the emotion embedding; the seed gets latent_dim − style_latent
  int64_t audio_latent = 64;  // width of the speech (+ text) embedding per frame
  int64_t layers = 8;         // transformer encoder layers
  int64_t heads = 4;          // transformer attention heads
  int64_t ff_size = 1024;     // transformer feed-forward width
  int64_t local_heads = 8;    // heads of the cross-local attention / rotary split
  int64_t attention_window = 11;  // cross-local attention window
  // [ours] h = m + attention(m) instead of DSG's h = attention(m). DSG's projection-free
  // attention replaces every frame by a softmax average over its 1-22 frame band, so per-frame
  // detail (a beat, a word onset) survives only once training has grown the features enough to
  // sharpen that average; the residual keeps it from the first step. No parameters: DSG's
  // checkpoints load either way, and false reproduces DSG exactly.
  bool local_residual = false;
  double dropout = 0.1;
  int64_t max_timesteps = 5000;  // rows of the sinusoidal timestep table
  std::vector<std::string> styles = {"Happy", "Sad", "Neutral", "Old", "Angry", "Relaxed"};

  int64_t style_dim() const { return static_cast<int64_t>(styles.size()); }
  int64_t seed_latent() const { return latent_dim - style_latent; }
  bool has_text() const { return text_dim > 0; }
  // Throws a dg::Error naming the first inconsistent field, as "config: heads" or, with
  // keys = "model.", as the run configuration names it ("model.heads").
  void validate(const std::string& keys = "") const;
};

DG_NAMESPACE_END
