// A 64-byte aligned, reference-counted buffer of `real`. Tensors share one by shared_ptr, so
// reshape/view never copy. Live bytes are counted so tests can prove that a no_grad forward
// retains nothing and benchmarks can report the model's own footprint.
//
// A weight's storage may also carry a packed copy of it for the inference GEMM
// (Tensor::pack_for_gemm). Every mutable access to the data drops it, so a pack can never be
// stale: whatever writes the weights (the optimizer, a checkpoint load, a test
// poking values) has to ask for a non-const pointer first.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class PackedMatrix;

class Storage {
 public:
  explicit Storage(int64_t count);  // uninitialised
  ~Storage();
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;

  real* data() {
    if (pack_) [[unlikely]] drop_pack();
    return data_;
  }
  const real* data() const { return data_; }
  int64_t count() const { return count_; }

  // Bytes held by all live Storage objects of this scalar type, and the peak since reset.
  static int64_t live_bytes();
  static int64_t peak_bytes();
  static void reset_peak();

  // The packed copy of the elements from `offset` on, or nullptr.
  const std::shared_ptr<const PackedMatrix>* pack(int64_t offset) const {
    return pack_ && pack_offset_ == offset ? &pack_ : nullptr;
  }
  void set_pack(std::shared_ptr<const PackedMatrix> pack, int64_t offset) const;
  void drop_pack() const;

 private:
  mutable std::shared_ptr<const PackedMatrix> pack_;  // a cache of the values: logically const
  mutable int64_t pack_offset_ = 0;
  real* data_ = nullptr;
  int64_t count_ = 0;
};

DG_NAMESPACE_END
