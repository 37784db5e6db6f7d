#include "eval/signal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

double mean_of(const std::vector<double>& x) {
  DG_CHECK(!x.empty(), "mean of an empty series");
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double pearson_r(const std::vector<double>& a, const std::vector<double>& b) {
  DG_CHECK(a.size() == b.size(), "pearson_r: series of ", a.size(), " and ", b.size(), " values");
  DG_CHECK(a.size() >= 2, "pearson_r: needs at least 2 values, got ", a.size());
  const double ma = mean_of(a), mb = mean_of(b);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  // A constant series has no correlation; relative threshold so that float noise on a constant
  // signal does not produce a spurious ±1.
  const double tiny = 1e-24 * static_cast<double>(a.size());
  if (saa <= tiny * (1 + ma * ma) || sbb <= tiny * (1 + mb * mb)) return std::numeric_limits<double>::quiet_NaN();
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> centred_moving_average(const std::vector<double>& x, int window) {
  DG_CHECK(window >= 1 && window % 2 == 1, "centred_moving_average: the window must be odd, got ", window);
  const int64_t n = static_cast<int64_t>(x.size()), h = window / 2;
  std::vector<double> prefix(x.size() + 1, 0.0);  // (n + 1) running sums
  for (int64_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> y(x.size());
  for (int64_t i = 0; i < n; ++i) {
    const int64_t lo = std::max<int64_t>(0, i - h), hi = std::min<int64_t>(n, i + h + 1);
    y[i] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return y;
}

int centred_window(double seconds, double fps) {
  DG_CHECK(seconds >= 0 && fps > 0, "centred_window: bad duration ", seconds, " s or rate ", fps);
  return 2 * static_cast<int>(std::lround(seconds * fps / 2)) + 1;
}

std::vector<double> rms_envelope(const std::vector<float>& samples, int rate, double fps, int64_t frames) {
  DG_CHECK(rate > 0 && fps > 0 && frames >= 0, "rms_envelope: bad rate ", rate, " or fps ", fps);
  std::vector<double> env(static_cast<size_t>(frames), 0.0);
  const int64_t n = static_cast<int64_t>(samples.size());
  for (int64_t k = 0; k < frames; ++k) {
    const int64_t lo = std::min<int64_t>(n, static_cast<int64_t>(std::llround(k * rate / fps)));
    const int64_t hi = std::min<int64_t>(n, static_cast<int64_t>(std::llround((k + 1) * rate / fps)));
    double s = 0;
    for (int64_t i = lo; i < hi; ++i) s += double(samples[i]) * samples[i];
    env[k] = hi > lo ? std::sqrt(s / static_cast<double>(hi - lo)) : 0.0;
  }
  return env;
}

DG_NAMESPACE_END
