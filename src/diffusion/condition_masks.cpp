#include "diffusion/condition_masks.hpp"

DG_NAMESPACE_BEGIN

namespace {
// keep = 1 − Bernoulli(p_drop)
Tensor keep_mask(int64_t batch, double p_drop, Generator& gen, const char* name) {
  Tensor m = Tensor::empty({batch}, name);
  gen.bernoulli(m.data(), batch, p_drop);
  for (int64_t i = 0; i < batch; ++i) m[i] = real(1) - m[i];
  return m;
}
}  // namespace

ConditionMasks sample_condition_masks(int64_t batch, double p_drop_style, double p_drop_seed, Generator& gen) {
  ConditionMasks m;
  m.style_keep = keep_mask(batch, p_drop_style, gen, "style_keep");
  m.seed_keep = keep_mask(batch, p_drop_seed, gen, "seed_keep");
  return m;
}

DG_NAMESPACE_END
