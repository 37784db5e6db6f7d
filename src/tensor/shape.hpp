// N-D shapes and the broadcasting rule (NumPy's: align trailing axes, size 1 stretches).
#pragma once
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class Shape {
 public:
  Shape() = default;
  Shape(std::initializer_list<int64_t> dims) : dims_(dims) {}
  explicit Shape(std::vector<int64_t> dims) : dims_(std::move(dims)) {}

  int ndim() const { return static_cast<int>(dims_.size()); }
  int64_t numel() const;
  // Axis sizes; negative axes count from the end (-1 = last).
  int64_t operator[](int axis) const { return dims_[normalize_axis(axis)]; }
  int64_t& operator[](int axis) { return dims_[normalize_axis(axis)]; }
  int normalize_axis(int axis) const;  // throws on out-of-range axes
  const std::vector<int64_t>& dims() const { return dims_; }
  std::vector<int64_t> strides() const;  // row-major, in elements

  bool operator==(const Shape& o) const { return dims_ == o.dims_; }
  bool operator!=(const Shape& o) const { return dims_ != o.dims_; }
  std::string str() const;  // "(2, 3, 4)"

 private:
  std::vector<int64_t> dims_;
};

// The broadcast of two shapes, or a dg::Error naming both.
Shape broadcast_shapes(const Shape& a, const Shape& b);

DG_NAMESPACE_END
