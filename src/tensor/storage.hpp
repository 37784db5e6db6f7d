// A 64-byte aligned, reference-counted buffer of `real`. Tensors share one by shared_ptr, so
// reshape/view never copy. Live bytes are counted so tests can prove that a no_grad forward
// retains nothing and benchmarks can report the model's own footprint.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class Storage {
 public:
  explicit Storage(int64_t count);  // uninitialised
  ~Storage();
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;

  real* data() { return data_; }
  const real* data() const { return data_; }
  int64_t count() const { return count_; }

  // Bytes held by all live Storage objects of this scalar type, and the peak since reset.
  static int64_t live_bytes();
  static int64_t peak_bytes();
  static void reset_peak();

 private:
  real* data_ = nullptr;
  int64_t count_ = 0;
};

DG_NAMESPACE_END
