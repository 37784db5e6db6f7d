// Seeded random tensors for tests: the one place they are drawn. The same seed gives the same
// values at any thread count (Generator is counter-based).
#pragma once
#include <cstdint>
#include <string>

#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

namespace dgtest {

// Uniform values in [lo, hi) from Generator(seed).
inline dg::Tensor random_uniform(const dg::Shape& shape, uint64_t seed, double lo = -1, double hi = 1) {
  dg::Generator g(seed);
  dg::Tensor t = dg::Tensor::empty(shape, "uniform");
  g.uniform(t.data(), t.numel());
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<dg::real>(lo + (hi - lo) * t[i]);
  return t;
}

// scale · N(0, 1) values drawn from `g` (which advances), for tests that draw several tensors
// from one stream.
inline dg::Tensor random_normal(const dg::Shape& shape, dg::Generator& g, double scale = 1) {
  dg::Tensor t = dg::Tensor::empty(shape, "normal");
  g.normal(t.data(), t.numel());
  if (scale != 1)
    for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<dg::real>(scale * t[i]);
  return t;
}

// scale · N(0, 1) values from Generator(seed).
inline dg::Tensor random_normal(const dg::Shape& shape, uint64_t seed, double scale = 1) {
  dg::Generator g(seed);
  return random_normal(shape, g, scale);
}

}  // namespace dgtest
