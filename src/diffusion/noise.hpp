// Gaussian noise for the diffusion forward process, B·M·D values per training step (6.4 M at
// batch 64), where Generator::normal's one Philox block and one log/cos per value cost about
// a fifth of a small model's step. Here each Philox block gives two values (the Box–Muller pair
// R·cos θ and R·sin θ), halving the work; still counter-based, so the values depend only on
// (seed, offset) and never on the thread count.
#pragma once
#include <cstdint>

#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// Fills out[0..n) with N(0, 1) values and advances `gen` by ⌈n/2⌉ draws.
void fill_normal_pairs(Generator& gen, real* out, int64_t n);
// The same values one pair at a time, without threads: the reference the kernel is tested against.
void fill_normal_pairs_ref(Generator& gen, real* out, int64_t n);

DG_NAMESPACE_END
