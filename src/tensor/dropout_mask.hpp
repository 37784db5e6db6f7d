// A dropout mask that is never stored.
//
// Element i is kept iff word i of a Philox stream with its own key is below (1 − p)·2³²
// (four elements per Philox call). The key is drawn once from the caller's Generator, so the
// mask is reproducible, independent of the thread count, and the backward pass regenerates
// exactly the forward's mask instead of keeping a tensor of it alive.
#pragma once
#include <cstdint>

#include "tensor/cpu_isa.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

struct DropoutMask {
  bool active = false;     // false: keep everything, scale 1
  uint64_t key = 0;
  int64_t first = 0;       // the element index of local element 0 in the whole batch
  uint32_t threshold = 0;  // keep iff word < threshold
  real scale = 1;          // 1 / (1 − p)

  // Inactive unless training and p > 0; draws the key from gen otherwise. `numel`: the elements
  // of the batch-first tensor the mask covers; with a batch share set on gen (data-parallel
  // training) local element i is element first + i of the whole batch's tensor.
  static DropoutMask draw(Generator& gen, double p, bool training, int64_t numel = -1);
  // out[k] = scale or 0 for elements begin + k, k < n, on the active_isa() kernel.
  void fill(int64_t begin, int64_t n, real* out) const;
  // The same on one variant (tensor/cpu_isa.hpp): every variant gives the same values.
  void fill(int64_t begin, int64_t n, real* out, Isa isa) const;
  bool keep(int64_t i) const;  // one element (the reference kernels)
};

DG_NAMESPACE_END
