// Small helpers the kernel tests share: seeded normal tensors and the largest difference.
#pragma once
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

namespace dgtest {

// N(0, 1) values from Generator(seed).
inline dg::Tensor normal_tensor(const dg::Shape& shape, uint64_t seed) {
  dg::Generator g(seed);
  dg::Tensor t = dg::Tensor::empty(shape, "normal");
  g.normal(t.data(), t.numel());
  return t;
}

// max |a − b| over the elements; the two must hold the same number of values.
inline double max_abs_diff(const dg::Tensor& a, const dg::Tensor& b) {
  REQUIRE(a.numel() == b.numel());
  double m = 0;
  for (int64_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(double(a[i]) - double(b[i])));
  return m;
}

}  // namespace dgtest
