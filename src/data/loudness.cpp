#include "data/loudness.hpp"

#include <ebur128.h>

#include <cmath>
#include <limits>
#include <memory>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

struct Ebur128Closer {
  void operator()(ebur128_state* s) const { ebur128_destroy(&s); }
};

struct Biquad {
  double b0, b1, b2, a1, a2;  // normalised by a0
};

// Robert Bristow-Johnson's cookbook formulas, as pyloudnorm uses them.
Biquad rbj_high_shelf(double gain_db, double q, double fc, double rate) {
  const double A = std::pow(10.0, gain_db / 40.0), w0 = 2.0 * M_PI * fc / rate;
  const double alpha = std::sin(w0) / (2.0 * q), c = std::cos(w0), sa = 2.0 * std::sqrt(A) * alpha;
  const double a0 = (A + 1) - (A - 1) * c + sa;
  return {A * ((A + 1) + (A - 1) * c + sa) / a0, -2 * A * ((A - 1) + (A + 1) * c) / a0,
          A * ((A + 1) + (A - 1) * c - sa) / a0, 2 * ((A - 1) - (A + 1) * c) / a0, ((A + 1) - (A - 1) * c - sa) / a0};
}

Biquad rbj_high_pass(double q, double fc, double rate) {
  const double w0 = 2.0 * M_PI * fc / rate, alpha = std::sin(w0) / (2.0 * q), c = std::cos(w0);
  const double a0 = 1 + alpha;
  return {(1 + c) / 2 / a0, -(1 + c) / a0, (1 + c) / 2 / a0, -2 * c / a0, (1 - alpha) / a0};
}

// Direct form II transposed in double (scipy.signal.lfilter), output stored as float32 like the
// reference's float32 array.
void filter_in_place(std::vector<float>& x, const Biquad& f) {
  double z1 = 0, z2 = 0;
  for (float& v : x) {
    const double in = v, out = f.b0 * in + z1;
    z1 = f.b1 * in - f.a1 * out + z2;
    z2 = f.b2 * in - f.a2 * out;
    v = static_cast<float>(out);
  }
}

}  // namespace

double ebur128_integrated_loudness(const std::vector<float>& samples, int rate) {
  DG_CHECK(rate > 0, "loudness: rate must be positive");
  DG_CHECK(samples.size() >= static_cast<size_t>(0.4 * rate), "loudness: need at least 400 ms of audio, got ",
           samples.size(), " samples at ", rate, " Hz");
  std::unique_ptr<ebur128_state, Ebur128Closer> st(ebur128_init(1, static_cast<unsigned long>(rate), EBUR128_MODE_I));
  DG_CHECK(st, "libebur128: cannot initialise at ", rate, " Hz");
  DG_CHECK(ebur128_add_frames_float(st.get(), samples.data(), samples.size()) == EBUR128_SUCCESS,
           "libebur128: adding frames failed");
  double lufs = 0;
  DG_CHECK(ebur128_loudness_global(st.get(), &lufs) == EBUR128_SUCCESS, "libebur128: loudness failed");
  return lufs;
}

double bs1770_loudness_pyloudnorm(const std::vector<float>& samples, int rate) {
  DG_CHECK(rate > 0, "loudness: rate must be positive");
  const double block = 0.4, step = 0.25;  // seconds; fraction of a block
  DG_CHECK(samples.size() >= static_cast<size_t>(block * rate), "loudness: need at least 400 ms of audio, got ",
           samples.size(), " samples at ", rate, " Hz");
  std::vector<float> y = samples;  // (N,)
  filter_in_place(y, rbj_high_shelf(4.0, 1.0 / std::sqrt(2.0), 1500.0, rate));
  filter_in_place(y, rbj_high_pass(0.5, 38.0, rate));

  const double seconds = double(y.size()) / rate;
  const int64_t n_blocks = static_cast<int64_t>(std::nearbyint((seconds - block) / (block * step))) + 1;
  std::vector<double> z(static_cast<size_t>(n_blocks)), l(z.size());  // mean square, loudness per block
  for (int64_t j = 0; j < n_blocks; ++j) {
    const int64_t lo = static_cast<int64_t>(block * (j * step) * rate);
    const int64_t hi = std::min<int64_t>(static_cast<int64_t>(block * (j * step + 1) * rate), y.size());
    double sum = 0;
    for (int64_t i = lo; i < hi; ++i) sum += double(y[i]) * double(y[i]);
    z[j] = sum / (block * rate);
    l[j] = -0.691 + 10.0 * std::log10(z[j]);
  }
  auto gated_mean = [&](double threshold, bool strict) {
    double sum = 0;
    int64_t count = 0;
    for (int64_t j = 0; j < n_blocks; ++j)
      if ((strict ? l[j] > threshold : l[j] >= threshold) && l[j] >= -70.0) sum += z[j], ++count;
    return count ? sum / count : std::numeric_limits<double>::quiet_NaN();
  };
  const double abs_mean = gated_mean(-70.0, false);
  if (!(abs_mean > 0)) return -std::numeric_limits<double>::infinity();
  const double relative = -0.691 + 10.0 * std::log10(abs_mean) - 10.0;
  const double mean = gated_mean(relative, true);
  if (!(mean > 0)) return -std::numeric_limits<double>::infinity();
  return -0.691 + 10.0 * std::log10(mean);
}

double loudness_gain(double measured_lufs, double target_lufs) {
  if (!std::isfinite(measured_lufs)) return 1.0;
  return std::pow(10.0, (target_lufs - measured_lufs) / 20.0);
}

double normalize_loudness_ebur128(std::vector<float>& samples, int rate, double target_lufs) {
  const double gain = loudness_gain(ebur128_integrated_loudness(samples, rate), target_lufs);
  for (float& s : samples) s = static_cast<float>(s * gain);
  return gain;
}

DG_NAMESPACE_END
