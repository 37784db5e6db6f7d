// The container for per-frame features in the data layer: rows are frames, columns are
// dimensions, float64, row-major (so a row is one contiguous frame, as in the .npy/HDF5 files).
#pragma once
#include <Eigen/Core>
#include <string>

#include "tensor/error.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The same values as a model tensor (rows, cols), rounded to `real`.
inline Tensor to_tensor(const FeatureMatrix& m, const std::string& name = "") {
  Tensor t = Tensor::empty(Shape{m.rows(), m.cols()}, name);  // (rows, cols)
  for (int64_t i = 0; i < m.size(); ++i) t[i] = static_cast<real>(m.data()[i]);
  return t;
}

// A model tensor (rows, cols) as features.
inline FeatureMatrix to_feature_matrix(const Tensor& t) {
  DG_CHECK(t.ndim() == 2, "to_feature_matrix: need (rows, cols), got ", t.describe());
  FeatureMatrix m(t.dim(0), t.dim(1));
  for (int64_t i = 0; i < t.numel(); ++i) m.data()[i] = t[i];
  return m;
}

DG_NAMESPACE_END
