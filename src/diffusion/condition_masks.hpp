// Condition dropout for classifier-free training (SPEC §2): per sample, the style and the seed
// are dropped independently, each with its own Bernoulli probability. Dropping both is the
// paper's unconditional condition c∅.
#pragma once
#include <cstdint>

#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

struct ConditionMasks {
  Tensor style_keep;  // (B,) 1 = keep, 0 = drop
  Tensor seed_keep;   // (B,)
};

// Draws the style mask, then the seed mask (B draws each) from `gen`.
ConditionMasks sample_condition_masks(int64_t batch, double p_drop_style, double p_drop_seed, Generator& gen);

DG_NAMESPACE_END
