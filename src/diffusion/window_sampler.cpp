#include "diffusion/window_sampler.hpp"

#include <numeric>
#include <utility>

#include "tensor/error.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

WindowSampler::WindowSampler(int64_t n_windows, int64_t batch_size, uint64_t seed)
    : n_windows_(n_windows), batch_size_(batch_size), seed_(seed) {
  DG_CHECK(batch_size >= 1, "batch size must be at least 1, got ", batch_size);
  DG_CHECK(n_windows >= batch_size, "the dataset has ", n_windows, " windows, fewer than one batch of ", batch_size,
           " (the last incomplete batch is dropped)");
}

std::vector<int64_t> WindowSampler::permutation(int64_t n, uint64_t seed, int64_t epoch) {
  std::vector<int64_t> p(static_cast<size_t>(n));
  std::iota(p.begin(), p.end(), int64_t{0});
  // Each epoch reads its own counter range of the stream (2^40 draws apart).
  Generator g(seed);
  g.set_state(seed, static_cast<uint64_t>(epoch) << 40);
  for (int64_t i = n - 1; i > 0; --i) {
    const auto j = static_cast<int64_t>(g.next_below(static_cast<uint64_t>(i + 1)));
    std::swap(p[static_cast<size_t>(i)], p[static_cast<size_t>(j)]);
  }
  return p;
}

void WindowSampler::prepare_epoch() {
  if (prepared_epoch_ == epoch_) return;
  order_ = permutation(n_windows_, seed_, epoch_);
  prepared_epoch_ = epoch_;
}

std::vector<int64_t> WindowSampler::next_batch() {
  if (cursor_ >= batches_per_epoch()) {
    ++epoch_;
    cursor_ = 0;
  }
  prepare_epoch();
  const auto begin = order_.begin() + cursor_ * batch_size_;
  ++cursor_;
  return std::vector<int64_t>(begin, begin + batch_size_);
}

void WindowSampler::set_state(int64_t epoch, int64_t cursor) {
  DG_CHECK(epoch >= 0 && cursor >= 0 && cursor <= batches_per_epoch(), "invalid data-order state: epoch ", epoch,
           ", batch ", cursor, " of ", batches_per_epoch());
  epoch_ = epoch;
  cursor_ = cursor;
}

DG_NAMESPACE_END
