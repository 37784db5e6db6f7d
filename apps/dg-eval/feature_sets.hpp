// Reading dg-eval's inputs: an (n, d) feature set from .npy.
#pragma once
#include <string>

#include "data/feature_matrix.hpp"

namespace dg {

// An (n, d) float32/float64 .npy as a matrix; another rank, no rows or non-finite values are
// dg::Errors naming the file.
FeatureMatrix read_feature_set(const std::string& path);

}  // namespace dg
