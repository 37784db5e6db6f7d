// Tensor: float32 (or double, see real.hpp), contiguous row-major, N-D, named.
//
// A Tensor is a shape plus a window (offset, numel) into a shared Storage. Every tensor is
// contiguous: reshape/view and slicing along axis 0 share storage; permute/transpose/narrow
// along other axes copy explicitly. Value semantics are those of a handle: copying a Tensor
// shares its storage; clone() copies the data.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "tensor/bf16.hpp"
#include "tensor/error.hpp"
#include "tensor/shape.hpp"
#include "tensor/storage.hpp"

DG_NAMESPACE_BEGIN

class Tensor {
 public:
  Tensor() = default;  // undefined: defined() == false
  // Uninitialised storage of the given shape.
  static Tensor empty(const Shape& shape, std::string name = "");
  static Tensor zeros(const Shape& shape, std::string name = "");
  static Tensor full(const Shape& shape, real value, std::string name = "");
  static Tensor from(const Shape& shape, const std::vector<real>& values, std::string name = "");
  static Tensor scalar(real value, std::string name = "");

  bool defined() const { return storage_ != nullptr; }
  const Shape& shape() const { return shape_; }
  int ndim() const { return shape_.ndim(); }
  int64_t dim(int axis) const { return shape_[axis]; }
  int64_t numel() const { return shape_.numel(); }

  real* data() { return storage_->data() + offset_; }
  // Through a const Storage: reading must not drop a packed copy (see Storage::data()).
  const real* data() const { return static_cast<const Storage&>(*storage_).data() + offset_; }
  real& operator[](int64_t i) { return data()[i]; }
  real operator[](int64_t i) const { return data()[i]; }
  real item() const;  // the value of a one-element tensor

  const std::string& name() const { return name_; }
  Tensor& set_name(std::string name) {
    name_ = std::move(name);
    return *this;
  }
  // "name(2, 3)" for messages.
  std::string describe() const;

  // Views (share storage). One axis of reshape may be -1.
  Tensor reshape(const Shape& shape) const;
  Tensor view(const Shape& shape) const { return reshape(shape); }
  // Rows [start, start+len) of axis 0: contiguous, so a view.
  Tensor rows(int64_t start, int64_t len) const;

  // Copies.
  Tensor clone(std::string name = "") const;
  Tensor permute(const std::vector<int>& axes) const;
  Tensor transpose(int a, int b) const;
  Tensor narrow(int axis, int64_t start, int64_t len) const;

  // A 2-D weight (N, K) packed for the inference GEMM (packed_gemm.hpp), kept beside the values
  // until the next mutable access to them. pack_for_gemm() is idempotent; packed() is nullptr
  // when there is no current pack for exactly this tensor. A pack in another precision than
  // asked (after effective_precision(): bf16 falls back to float32 without AVX512-BF16) is
  // replaced.
  void pack_for_gemm(Precision precision = Precision::Float32) const;
  const PackedMatrix* packed() const;

  void fill(real value);
  void copy_from(const Tensor& src);  // same numel, any shapes
  bool shares_storage_with(const Tensor& o) const { return storage_ && storage_ == o.storage_; }
  std::vector<real> to_vector() const;

 private:
  std::shared_ptr<Storage> storage_;
  int64_t offset_ = 0;
  Shape shape_;
  std::string name_;
};

// Throws a dg::Error naming both tensors when their shapes differ.
void check_same_shape(const Tensor& a, const Tensor& b, const char* what);

DG_NAMESPACE_END
