// The largest difference between two tensors (the kernel tests' comparison).
#pragma once
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "tensor/tensor.hpp"

namespace dgtest {

// max |a − b| over the elements; the two must hold the same number of values.
inline double max_abs_diff(const dg::Tensor& a, const dg::Tensor& b) {
  REQUIRE(a.numel() == b.numel());
  double m = 0;
  for (int64_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(double(a[i]) - double(b[i])));
  return m;
}

}  // namespace dgtest
