// Rotary position encoding, NeoX half-split, per head (SPEC §1 step 8).
//
// x (B, L, C) is split into H contiguous heads of hd = C/H channels. For row l, position
// p = pos0 + l and k = 0…hd/2−1: f_k = p · 10000^(−2k/hd); with u1 = u[0:hd/2], u2 = u[hd/2:hd]
//   rot(u) = [u1·cos f − u2·sin f,  u2·cos f + u1·sin f].
// The backward pass is the inverse rotation (f → −f) of the gradient.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// cos and sin tables (L, hd/2) for positions pos0 … pos0+L−1, computed in double.
struct RotaryTable {
  int64_t len = 0, half = 0;
  std::vector<real> cos, sin;  // (L, hd/2)
};
RotaryTable make_rotary_table(int64_t len, int64_t head_dim, int64_t pos0);

//   x, y: (B, L, C) with C = H · hd; y may alias x.  inverse = the backward pass.
void rotary_apply(const RotaryTable& table, const real* x, real* y, int64_t batch, int64_t heads, bool inverse);
// Naive reference: recomputes every angle in double.
void rotary_apply_ref(const real* x, real* y, int64_t batch, int64_t len, int64_t heads, int64_t head_dim,
                      int64_t pos0, bool inverse);

DG_NAMESPACE_END
