// The container for per-frame features in the data layer: rows are frames, columns are
// dimensions, float64, row-major (so a row is one contiguous frame, as in the .npy/HDF5 files).
#pragma once
#include <Eigen/Core>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

DG_NAMESPACE_END
