// A 64-byte aligned, reference-counted buffer of `real`. Tensors share one by shared_ptr, so
// reshape/view never copy. Live bytes are counted so tests can prove that a no_grad forward
// retains nothing and benchmarks can report the model's own footprint.
//
// A weight's storage may also carry packed copies of it: for the inference GEMM
// (Tensor::pack_for_gemm), and the two bf16 packs of mixed-precision training
// (Tensor::bf16_product_pack). Every mutable access to the data drops them all, so a pack can
// never be stale: whatever writes the weights (the optimizer, a checkpoint load, a test
// poking values) has to ask for a non-const pointer first.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class PackedMatrix;

// What a cached pack is for (one slot each).
enum class PackSlot { Gemm, ProductBF16, ProductBF16Transposed };
inline constexpr int kPackSlots = 3;

class Storage {
 public:
  explicit Storage(int64_t count);  // uninitialised
  ~Storage();
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;

  real* data() {
    if (has_pack_) [[unlikely]] drop_pack();
    return data_;
  }
  const real* data() const { return data_; }
  int64_t count() const { return count_; }

  // Bytes held by all live Storage objects of this scalar type, and the peak since reset.
  static int64_t live_bytes();
  static int64_t peak_bytes();
  static void reset_peak();

  // The packed copy of the elements from `offset` on for `slot`, or nullptr.
  const std::shared_ptr<const PackedMatrix>* pack(int64_t offset, PackSlot slot = PackSlot::Gemm) const {
    const int i = static_cast<int>(slot);
    return packs_[i] && pack_offsets_[i] == offset ? &packs_[i] : nullptr;
  }
  void set_pack(std::shared_ptr<const PackedMatrix> pack, int64_t offset, PackSlot slot = PackSlot::Gemm) const;
  void drop_pack() const;  // every slot

 private:
  mutable std::shared_ptr<const PackedMatrix> packs_[kPackSlots];  // caches of the values: logically const
  mutable int64_t pack_offsets_[kPackSlots] = {};
  mutable bool has_pack_ = false;
  real* data_ = nullptr;
  int64_t count_ = 0;
};

DG_NAMESPACE_END
