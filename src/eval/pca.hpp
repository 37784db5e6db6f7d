// Principal component analysis: fitted on one set of (n, d) features, applied to others, so
// that distances between sets are measured in the fitted set's main directions of variation.
#pragma once
#include <Eigen/Core>

#include "data/feature_matrix.hpp"

DG_NAMESPACE_BEGIN

struct Pca {
  Eigen::VectorXd mean;        // (d)
  Eigen::MatrixXd components;  // (d, k) orthonormal columns, by decreasing variance
  Eigen::VectorXd variance;    // (k) the variance along each component
  int k() const { return static_cast<int>(components.cols()); }
  // (n, d) -> (n, k)
  FeatureMatrix project(const FeatureMatrix& x) const;
};

// k is capped at min(d, n − 1); fewer than 2 rows is a dg::Error.
Pca fit_pca(const FeatureMatrix& x, int k);

DG_NAMESPACE_END
