// The order in which training windows are visited: a fresh seeded permutation every epoch,
// consecutive batches of it, the last incomplete batch dropped (PyTorch's drop_last).
//
// The whole state is (epoch, cursor), and the permutation of an epoch is a pure function of
// (seed, epoch), so a checkpoint that stores the two integers resumes at exactly the next batch.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class WindowSampler {
 public:
  // n_windows ≥ batch_size ≥ 1.
  WindowSampler(int64_t n_windows, int64_t batch_size, uint64_t seed);

  // Window indices of the next batch (batch_size of them, all distinct).
  std::vector<int64_t> next_batch();

  int64_t batches_per_epoch() const { return n_windows_ / batch_size_; }
  int64_t epoch() const { return epoch_; }
  int64_t cursor() const { return cursor_; }  // batches of this epoch already handed out
  void set_state(int64_t epoch, int64_t cursor);

  // The permutation of [0, n) used for `epoch` (Fisher–Yates over a Philox stream).
  static std::vector<int64_t> permutation(int64_t n, uint64_t seed, int64_t epoch);

 private:
  void prepare_epoch();
  int64_t n_windows_, batch_size_;
  uint64_t seed_;
  int64_t epoch_ = 0, cursor_ = 0;
  int64_t prepared_epoch_ = -1;
  std::vector<int64_t> order_;  // (n_windows,) permutation of the current epoch
};

DG_NAMESPACE_END
