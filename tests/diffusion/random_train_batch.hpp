// A random training batch for a model configuration: normal motion and audio, sample i in
// style i mod S. Shared by the data-parallel tests of this area.
#pragma once
#include "common/test_configs.hpp"
#include "diffusion/trainer.hpp"

namespace dgtest {

inline dg::TrainBatch random_train_batch(const dg::DenoiserConfig& c, int64_t B, uint64_t seed) {
  dg::TrainBatch b;
  b.motion = random_normal(dg::Shape{B, c.n_poses, c.motion_dim}, seed);      // (B, M, D)
  b.audio = random_normal(dg::Shape{B, c.n_poses, c.audio_dim}, seed + 1);    // (B, M, A)
  b.style = dg::Tensor::zeros(dg::Shape{B, c.style_dim()});                   // (B, S) one-hot
  for (int64_t i = 0; i < B; ++i) b.style[i * c.style_dim() + i % c.style_dim()] = 1;
  return b;
}

}  // namespace dgtest
