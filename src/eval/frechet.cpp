#include "eval/frechet.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Gaussian fit_gaussian(const FeatureMatrix& x, const std::string& what) {
  DG_CHECK(x.rows() >= 2, what, ": ", x.rows(), " sample(s); a covariance needs at least 2");
  DG_CHECK(x.cols() >= 1, what, ": the samples have no dimensions");
  DG_CHECK(x.allFinite(), what, ": non-finite values (NaN or inf)");
  Gaussian g;
  g.mean = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - g.mean.transpose();  // (n, d)
  g.cov = centred.transpose() * centred / static_cast<double>(x.rows() - 1);
  return g;
}

Eigen::MatrixXd psd_sqrt(const Eigen::MatrixXd& s) {
  DG_CHECK(s.rows() == s.cols(), "psd_sqrt: the matrix is ", s.rows(), "x", s.cols());
  const Eigen::MatrixXd sym = 0.5 * (s + s.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sym);
  DG_CHECK(eig.info() == Eigen::Success, "psd_sqrt: the eigendecomposition did not converge");
  Eigen::VectorXd lambda = eig.eigenvalues();  // ascending
  const double scale = std::max(std::abs(lambda.maxCoeff()), std::abs(lambda.minCoeff()));
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    DG_CHECK(lambda[i] >= -1e-10 * scale - 1e-300, "psd_sqrt: eigenvalue ", lambda[i],
             " is negative beyond rounding (largest ", scale, "): not a covariance");
    lambda[i] = std::sqrt(std::max(lambda[i], 0.0));
  }
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

double frechet_distance(const Gaussian& a, const Gaussian& b) {
  DG_CHECK(a.mean.size() == b.mean.size(), "Fréchet distance: ", a.mean.size(), "-d and ", b.mean.size(),
           "-d features");
  const Eigen::MatrixXd ra = psd_sqrt(a.cov);
  const Eigen::MatrixXd inner = ra * b.cov * ra;  // Σ^½ Σ̂ Σ^½, symmetric PSD
  const double tr_sqrt = psd_sqrt(inner).trace();
  const double fd = (a.mean - b.mean).squaredNorm() + a.cov.trace() + b.cov.trace() - 2 * tr_sqrt;
  // Rounding can take an FD of identical sets a hair below zero.
  return std::max(fd, 0.0);
}

double frechet_distance(const FeatureMatrix& real, const FeatureMatrix& generated) {
  DG_CHECK(real.cols() == generated.cols(), "Fréchet distance: the real features are ", real.cols(),
           "-d, the generated ", generated.cols(), "-d");
  return frechet_distance(fit_gaussian(real, "real set"), fit_gaussian(generated, "generated set"));
}

DG_NAMESPACE_END
