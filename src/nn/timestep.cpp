#include "nn/timestep.hpp"

#include <cmath>

#include "autograd/ops.hpp"

DG_NAMESPACE_BEGIN

Tensor sinusoidal_table(int64_t rows, int64_t width) {
  Tensor pe = Tensor::empty(Shape{rows, width}, "timestep_table");  // (rows, C)
  for (int64_t i = 0; 2 * i < width; ++i) {
    const double w = std::exp(-std::log(10000.0) * static_cast<double>(2 * i) / static_cast<double>(width));
    for (int64_t p = 0; p < rows; ++p) {
      pe[p * width + 2 * i] = static_cast<real>(std::sin(static_cast<double>(p) * w));
      if (2 * i + 1 < width) pe[p * width + 2 * i + 1] = static_cast<real>(std::cos(static_cast<double>(p) * w));
    }
  }
  return pe;
}

TimestepEmbedder::TimestepEmbedder(int64_t width, int64_t max_timesteps, Generator& init)
    : time_embed_0(width, width, init), time_embed_2(width, width, init),
      table_(sinusoidal_table(max_timesteps, width)) {
  register_module("time_embed.0", time_embed_0);
  register_module("time_embed.2", time_embed_2);
}

Var TimestepEmbedder::forward(const std::vector<int64_t>& t) const {
  const int64_t rows = table_.dim(0);
  for (size_t i = 0; i < t.size(); ++i)
    DG_CHECK(t[i] >= 0 && t[i] < rows, "timestep t[", i, "] = ", t[i], " is outside [0, ", rows, ")");
  Var pe = gather_rows(table_, t);  // (B, C)
  return time_embed_2.forward(silu(time_embed_0.forward(pe)));
}

DG_NAMESPACE_END
