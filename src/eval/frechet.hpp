// The Fréchet distance between two Gaussians fitted to feature sets (FGD, DeepGesture eq. 10):
//   FD = ‖μ̂ − μ‖² + Tr(Σ + Σ̂ − 2(ΣΣ̂)^½)
// with Tr((ΣΣ̂)^½) computed by the symmetric route Tr((Σ^½ Σ̂ Σ^½)^½): both square roots are of
// symmetric positive semi-definite matrices, taken through eigendecompositions with tiny
// negative eigenvalues (rounding) clamped to zero. Unlike a general sqrtm this stays real and
// accurate for ill-conditioned and rank-deficient covariances (e.g. fewer samples than dims).
#pragma once
#include <Eigen/Core>
#include <string>

#include "data/feature_matrix.hpp"

DG_NAMESPACE_BEGIN

struct Gaussian {
  Eigen::VectorXd mean;  // (d)
  Eigen::MatrixXd cov;   // (d, d), unbiased (n − 1), as numpy.cov
};

// (n, d) rows = samples. `what` names the set in errors: fewer than 2 rows (no covariance),
// no columns or non-finite values are dg::Errors.
Gaussian fit_gaussian(const FeatureMatrix& x, const std::string& what);

// Symmetric PSD square root through the eigendecomposition; eigenvalues below zero (down to
// −1e-10 of the largest, the size of rounding error) are clamped, larger negative ones are a
// dg::Error (the input is not a covariance).
Eigen::MatrixXd psd_sqrt(const Eigen::MatrixXd& s);

double frechet_distance(const Gaussian& a, const Gaussian& b);
// fit_gaussian on both sets (same width), then frechet_distance.
double frechet_distance(const FeatureMatrix& real, const FeatureMatrix& generated);

DG_NAMESPACE_END
