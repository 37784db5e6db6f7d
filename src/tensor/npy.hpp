// NumPy .npy and .npz files (format versions 1–3): float32/float64, little-endian, C order.
// Enough to exchange features with Python tools and other implementations.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

struct NpyArray {
  Shape shape;
  std::vector<double> values;  // row-major
};

// Reads '<f4' or '<f8' arrays; anything else (big-endian, Fortran order, ints, truncated
// data) is a dg::Error naming the file.
NpyArray read_npy(const std::string& path);
Tensor read_npy_tensor(const std::string& path);
// Every member of an .npz archive (np.savez, stored or deflated), keyed by its name without
// ".npy", in archive order.
std::vector<std::pair<std::string, NpyArray>> read_npz(const std::string& path);
// Writes atomically; float32 unless as_f64.
void write_npy(const std::string& path, const Shape& shape, const std::vector<double>& values, bool as_f64 = false);
void write_npy(const std::string& path, const Tensor& t);

DG_NAMESPACE_END
