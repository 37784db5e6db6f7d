#include "data/savgol.hpp"

#include <Eigen/Dense>

#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

std::vector<double> savgol_hat_matrix(int window, int order) {
  DG_CHECK(window >= 1 && window % 2 == 1, "Savitzky–Golay: the window must be a positive odd number, not ", window);
  DG_CHECK(order >= 0 && order < window, "Savitzky–Golay: the polynomial order (", order,
           ") must be smaller than the window (", window, ")");
  // Vandermonde matrix over centred offsets (better conditioned): V (window, order+1).
  const int half = window / 2;
  Eigen::MatrixXd V(window, order + 1);
  for (int i = 0; i < window; ++i)
    for (int p = 0; p <= order; ++p) V(i, p) = std::pow(static_cast<double>(i - half), p);
  // H = V·(VᵀV)⁻¹·Vᵀ, computed through a QR factorisation: H = Q·Qᵀ with Q (window, order+1).
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(V);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(window, order + 1);
  const Eigen::MatrixXd H = Q * Q.transpose();
  std::vector<double> out(static_cast<size_t>(window) * window);
  for (int i = 0; i < window; ++i)
    for (int k = 0; k < window; ++k) out[i * window + k] = H(i, k);
  return out;
}

namespace {
void filter_with(const std::vector<double>& H, double* x, int64_t n, int64_t stride, int window,
                 std::vector<double>& scratch) {
  const int half = window / 2;
  scratch.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) scratch[i] = x[i * stride];
  const double* centre = H.data() + static_cast<size_t>(half) * window;
  for (int64_t i = 0; i < n; ++i) {
    const double* row;
    int64_t start;
    if (i < half) {
      row = H.data() + i * window, start = 0;  // the polynomial of the first window
    } else if (i >= n - half) {
      row = H.data() + (i - (n - window)) * window, start = n - window;  // of the last window
    } else {
      row = centre, start = i - half;
    }
    double s = 0;
    for (int k = 0; k < window; ++k) s += row[k] * scratch[start + k];
    x[i * stride] = s;
  }
}
}  // namespace

void savgol_filter(double* x, int64_t n, int64_t stride, int window, int order) {
  const std::vector<double> H = savgol_hat_matrix(window, order);
  DG_CHECK(window <= n, "Savitzky–Golay: the window (", window, ") is longer than the signal (", n, " samples)");
  std::vector<double> scratch;
  filter_with(H, x, n, stride, window, scratch);
}

void savgol_filter_columns(std::vector<double>& values, int64_t rows, int64_t cols, int window, int order) {
  DG_CHECK(static_cast<int64_t>(values.size()) == rows * cols, "savgol_filter_columns: ", values.size(),
           " values for (", rows, ", ", cols, ")");
  const std::vector<double> H = savgol_hat_matrix(window, order);
  DG_CHECK(window <= rows, "Savitzky–Golay: the window (", window, ") is longer than the signal (", rows, " frames)");
  parallel_for(cols, rows * window, [&](int64_t begin, int64_t end) {
    std::vector<double> scratch;
    for (int64_t c = begin; c < end; ++c) filter_with(H, values.data() + c, rows, cols, window, scratch);
  });
}

DG_NAMESPACE_END
