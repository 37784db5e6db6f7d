// A counter-based random generator (Philox4x32-10, Salmon et al. 2011).
//
// Draw k of a call is a pure function of (seed, offset + k), so results never depend on the
// thread count or on how the work is split. The whole state is two integers, which makes it
// trivial to store in a checkpoint and resume exactly.
#pragma once
#include <array>
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

std::array<uint32_t, 4> philox4x32(uint64_t counter, uint64_t key);

class Generator {
 public:
  explicit Generator(uint64_t seed = 0) : seed_(seed) {}

  uint64_t seed() const { return seed_; }
  uint64_t offset() const { return offset_; }
  void set_state(uint64_t seed, uint64_t offset) {
    seed_ = seed;
    offset_ = offset;
  }

  // Data-parallel training (src/train/distributed.hpp): this process holds the samples
  // [first, first + count) of a larger batch, and the dropout masks drawn from this generator
  // (DropoutMask::draw) index the elements as in the whole batch, so every sample is dropped
  // the same at any rank count. count = 0 (the default): the process holds the whole batch.
  struct BatchShare {
    int64_t first = 0, count = 0;
  };
  void set_batch_share(BatchShare share) { share_ = share; }
  BatchShare batch_share() const { return share_; }

  // Fill out[0..n) and advance the stream by n draws (normal: by ⌈n/2⌉, one per pair).
  void uniform(real* out, int64_t n);                 // U[0, 1)
  void normal(real* out, int64_t n);                  // N(0, 1), Box-Muller pairs
  // out[0..n) = elements [begin, begin + n) of what normal(·, total) would write, bit for bit,
  // drawing little more than those; the stream advances as by normal(·, total).
  void normal_slice(real* out, int64_t begin, int64_t n, int64_t total);
  void bernoulli(real* out, int64_t n, double p);     // 1 with probability p, else 0
  double next_uniform();                               // one double in [0, 1)
  uint64_t next_below(uint64_t n);                     // uniform integer in [0, n)

 private:
  uint64_t take(int64_t n) {
    const uint64_t start = offset_;
    offset_ += static_cast<uint64_t>(n);
    return start;
  }
  uint64_t seed_ = 0;
  uint64_t offset_ = 0;
  BatchShare share_;  // not part of the stream's state (checkpoints keep seed and offset)
};

DG_NAMESPACE_END
