// A gesture autoencoder trained with our own engine, whose embedding gives FGD a learned feature
// space that depends on nobody's downloadable weights (the role of Yoon et al.'s FGD encoder).
//
// Input: windows of W = 32 frames (1.6 s at 20 fps) of the 1141-d motion features normalised with
// the dataset's statistics. Encoder: a per-frame Linear 1141 -> 64, GELU, flatten (W·64), Linear
// -> 256, GELU, Linear -> 32 (the embedding). Decoder: the mirror image. Trained on reconstruction
// (MSE) of random training windows with AdamW.
//
// File (HDF5, written atomically): root attrs format = "deepgesture-encoder", version = 1,
// window, motion_dim, frame_dim, hidden, embed_dim, step; /model/<dotted name> float32 weights
// (PyTorch's Linear layout); /stats/motion/{mean,std} the statistics the input is normalised with.
#pragma once
#include <memory>
#include <string>

#include "data/feature_matrix.hpp"
#include "data/norm_stats.hpp"
#include "nn/layers.hpp"

namespace dg {

struct EncoderConfig {
  int64_t window = 32, motion_dim = 1141, frame_dim = 64, hidden = 256, embed_dim = 32;
};

class GestureAutoencoder : public Module {
 public:
  GestureAutoencoder(const EncoderConfig& config, Generator& init);
  // (B, W, D) normalised windows -> (B, embed_dim)
  Var encode(const Var& x) const;
  // (B, embed_dim) -> (B, W, D)
  Var decode(const Var& z) const;
  const EncoderConfig& config() const { return cfg_; }

 private:
  EncoderConfig cfg_;
  Linear frame_in_, enc1_, enc2_, dec1_, dec2_, frame_out_;
};

struct GestureEncoderFile {
  std::unique_ptr<GestureAutoencoder> model;
  NormStats stats;
  int64_t step = 0;
};

void save_gesture_encoder(const std::string& path, const GestureAutoencoder& model, const NormStats& stats,
                          int64_t step);
GestureEncoderFile load_gesture_encoder(const std::string& path);

// The embeddings of a motion's windows (stride W/2): raw (frames, D) 20 fps features ->
// (windows, embed_dim); a motion shorter than W gives no rows.
FeatureMatrix embed_motion(const GestureEncoderFile& encoder, const FeatureMatrix& raw_features);

}  // namespace dg
