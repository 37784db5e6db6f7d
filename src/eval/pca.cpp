#include "eval/pca.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

FeatureMatrix Pca::project(const FeatureMatrix& x) const {
  DG_CHECK(x.cols() == mean.size(), "PCA: features are ", x.cols(), "-d, the PCA was fitted on ", mean.size(), "-d");
  return (x.rowwise() - mean.transpose()) * components;
}

Pca fit_pca(const FeatureMatrix& x, int k) {
  DG_CHECK(x.rows() >= 2, "PCA: ", x.rows(), " frame(s) to fit on; need at least 2");
  DG_CHECK(k >= 1, "PCA: k must be >= 1, got ", k);
  DG_CHECK(x.allFinite(), "PCA: non-finite values in the features");
  Pca p;
  p.mean = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - p.mean.transpose();  // (n, d)
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(x.rows() - 1);  // (d, d)
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  DG_CHECK(eig.info() == Eigen::Success, "PCA: the eigendecomposition did not converge");
  const int d = static_cast<int>(x.cols());
  k = std::min({k, d, static_cast<int>(x.rows()) - 1});
  p.components.resize(d, k);
  p.variance.resize(k);
  for (int i = 0; i < k; ++i) {  // eigenvalues ascend: take them from the end
    p.components.col(i) = eig.eigenvectors().col(d - 1 - i);
    p.variance[i] = std::max(0.0, eig.eigenvalues()[d - 1 - i]);
  }
  return p;
}

DG_NAMESPACE_END
