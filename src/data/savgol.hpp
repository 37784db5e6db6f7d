// Savitzky–Golay smoothing with SciPy's mode='interp' edges (scipy.signal.savgol_filter(x,
// window, order)): interior samples are the value at the centre of the least-squares polynomial
// fitted to the window around them; the first and last window/2 samples are the values of the
// polynomial fitted to the first (last) window samples.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// The (window × window) "hat" matrix H of the polynomial fit over offsets 0..window−1: the
// smoothed value at offset i of a window w is Σ_k H[i][k]·w[k]. Row window/2 holds the ordinary
// Savitzky–Golay coefficients. Row-major.
std::vector<double> savgol_hat_matrix(int window, int order);

// Smooths n samples spaced `stride` apart, in place. A dg::Error unless window is odd, order <
// window and window <= n.
void savgol_filter(double* x, int64_t n, int64_t stride, int window, int order);
// Each column of a (rows, cols) row-major matrix.
void savgol_filter_columns(std::vector<double>& values, int64_t rows, int64_t cols, int window, int order);

DG_NAMESPACE_END
