// The timestep embedder (SPEC §1 step 1): an interleaved sin/cos table and Linear–SiLU–Linear.
#pragma once
#include <vector>

#include "nn/layers.hpp"

DG_NAMESPACE_BEGIN

// pe[p, 2i] = sin(p·w_i), pe[p, 2i+1] = cos(p·w_i), w_i = exp(−ln(10000)·2i/C); (rows, C).
Tensor sinusoidal_table(int64_t rows, int64_t width);

class TimestepEmbedder : public Module {
 public:
  TimestepEmbedder(int64_t width, int64_t max_timesteps, Generator& init);
  // t (B,) integer steps -> (B, C)
  Var forward(const std::vector<int64_t>& t) const;
  Linear time_embed_0, time_embed_2;  // "time_embed.0", "time_embed.2"

 private:
  Var table_;  // (max_timesteps, C), a constant
};

DG_NAMESPACE_END
