#include "diffusion/gaussian.hpp"

#include <algorithm>
#include <cmath>

#include "autograd/ops.hpp"
#include "tensor/error.hpp"
#include "tensor/threads.hpp"

DG_NAMESPACE_BEGIN

namespace {

void check_timesteps(const NoiseSchedule& s, const Tensor& x, const std::vector<int64_t>& t, const char* what) {
  DG_CHECK(x.ndim() >= 1 && x.dim(0) == static_cast<int64_t>(t.size()), what, ": ", x.describe(), " has ",
           x.ndim() >= 1 ? x.dim(0) : 0, " rows for ", t.size(), " timesteps");
  for (int64_t ti : t) DG_CHECK(ti >= 0 && ti < s.steps(), what, ": timestep ", ti, " outside [0, ", s.steps(), ")");
}

// out[b, i] = a_b·x[b, i] + c_b·y[b, i] (+ e_b·z[b, i] when z is defined), per-row coefficients.
Tensor rowwise_combine(const Tensor& x, const std::vector<real>& a, const Tensor& y, const std::vector<real>& c,
                       const Tensor* z = nullptr, const std::vector<real>* e = nullptr) {
  Tensor out = Tensor::empty(x.shape(), x.name());
  const int64_t rows = x.dim(0), per_row = rows ? x.numel() / rows : 0;
  // Work is split into chunks of whole rows' pieces so the inner loop is a plain axpy.
  const int64_t chunk = 4096, chunks_per_row = (per_row + chunk - 1) / chunk;
  const real* px = x.data();
  const real* py = y.data();
  const real* pz = z ? z->data() : nullptr;
  real* po = out.data();
  parallel_for(rows * chunks_per_row, 2 * chunk, [&](int64_t begin, int64_t end) {
    for (int64_t k = begin; k < end; ++k) {
      const int64_t b = k / chunks_per_row, i0 = b * per_row + (k % chunks_per_row) * chunk,
                    i1 = std::min(i0 + chunk, (b + 1) * per_row);
      const real ab = a[static_cast<size_t>(b)], cb = c[static_cast<size_t>(b)];
      if (pz) {
        const real eb = (*e)[static_cast<size_t>(b)];
        for (int64_t i = i0; i < i1; ++i) po[i] = ab * px[i] + cb * py[i] + eb * pz[i];
      } else {
        for (int64_t i = i0; i < i1; ++i) po[i] = ab * px[i] + cb * py[i];
      }
    }
  });
  return out;
}

std::vector<real> lookup(const std::vector<double>& table, const std::vector<int64_t>& t) {
  std::vector<real> v(t.size());
  for (size_t b = 0; b < t.size(); ++b) v[b] = static_cast<real>(table[static_cast<size_t>(t[b])]);
  return v;
}

}  // namespace

std::vector<int64_t> sample_timesteps(int64_t batch, int64_t steps, Generator& gen) {
  DG_CHECK(steps >= 1, "sample_timesteps: steps must be >= 1");
  std::vector<int64_t> t(static_cast<size_t>(batch));
  for (auto& ti : t) ti = static_cast<int64_t>(gen.next_below(static_cast<uint64_t>(steps)));
  return t;
}

Tensor q_sample(const NoiseSchedule& s, const Tensor& x0, const std::vector<int64_t>& t, const Tensor& noise) {
  check_same_shape(x0, noise, "q_sample");
  check_timesteps(s, x0, t, "q_sample");
  return rowwise_combine(x0, lookup(s.sqrt_alphas_cumprod, t), noise, lookup(s.sqrt_one_minus_alphas_cumprod, t));
}

Tensor posterior_mean(const NoiseSchedule& s, const Tensor& x0, const Tensor& x_t, const std::vector<int64_t>& t) {
  check_same_shape(x0, x_t, "posterior_mean");
  check_timesteps(s, x0, t, "posterior_mean");
  return rowwise_combine(x0, lookup(s.posterior_mean_coef1, t), x_t, lookup(s.posterior_mean_coef2, t));
}

double posterior_variance(const NoiseSchedule& s, int64_t t) {
  DG_CHECK(t >= 0 && t < s.steps(), "posterior_variance: timestep ", t, " outside [0, ", s.steps(), ")");
  return s.posterior_variance[static_cast<size_t>(t)];
}

double posterior_log_variance(const NoiseSchedule& s, int64_t t) {
  DG_CHECK(t >= 0 && t < s.steps(), "posterior_log_variance: timestep ", t, " outside [0, ", s.steps(), ")");
  return s.posterior_log_variance_clipped[static_cast<size_t>(t)];
}

Tensor ddpm_step(const NoiseSchedule& s, const Tensor& x0_hat, const Tensor& x_t, const std::vector<int64_t>& t,
                 const Tensor& noise) {
  check_same_shape(x0_hat, x_t, "ddpm_step");
  check_same_shape(x0_hat, noise, "ddpm_step noise");
  check_timesteps(s, x0_hat, t, "ddpm_step");
  std::vector<real> sigma(t.size());
  for (size_t b = 0; b < t.size(); ++b)
    sigma[b] = t[b] > 0 ? static_cast<real>(std::exp(0.5 * s.posterior_log_variance_clipped[static_cast<size_t>(t[b])]))
                        : real(0);
  return rowwise_combine(x0_hat, lookup(s.posterior_mean_coef1, t), x_t, lookup(s.posterior_mean_coef2, t), &noise,
                         &sigma);
}

Tensor eps_from_x0(const NoiseSchedule& s, const Tensor& x_t, const std::vector<int64_t>& t, const Tensor& x0_hat) {
  check_same_shape(x_t, x0_hat, "eps_from_x0");
  check_timesteps(s, x_t, t, "eps_from_x0");
  std::vector<real> a(t.size()), c(t.size());
  for (size_t b = 0; b < t.size(); ++b) {
    const double ac = s.alphas_cumprod[static_cast<size_t>(t[b])];
    const double recip_m1 = std::sqrt(1.0 / ac - 1.0);
    // ε = (√(1/ᾱ)·x_t − x̂0) / √(1/ᾱ − 1)
    a[b] = static_cast<real>(std::sqrt(1.0 / ac) / recip_m1);
    c[b] = static_cast<real>(-1.0 / recip_m1);
  }
  return rowwise_combine(x_t, a, x0_hat, c);
}

Tensor ddim_step(const NoiseSchedule& s, const Tensor& x0_hat, const Tensor& x_t, const std::vector<int64_t>& t,
                 double eta, const Tensor& noise) {
  check_same_shape(x0_hat, x_t, "ddim_step");
  check_timesteps(s, x0_hat, t, "ddim_step");
  DG_CHECK(eta >= 0, "ddim_step: eta must be >= 0, got ", eta);
  const bool stochastic = eta > 0;
  if (stochastic) check_same_shape(x0_hat, noise, "ddim_step noise");
  const Tensor eps = eps_from_x0(s, x_t, t, x0_hat);
  std::vector<real> a(t.size()), c(t.size()), e(t.size());
  for (size_t b = 0; b < t.size(); ++b) {
    const size_t i = static_cast<size_t>(t[b]);
    const double ac = s.alphas_cumprod[i], acp = s.alphas_cumprod_prev[i];
    const double sigma = eta * std::sqrt((1.0 - acp) / (1.0 - ac)) * std::sqrt(1.0 - ac / acp);
    a[b] = static_cast<real>(std::sqrt(acp));
    c[b] = static_cast<real>(std::sqrt(std::max(0.0, 1.0 - acp - sigma * sigma)));
    e[b] = t[b] > 0 ? static_cast<real>(sigma) : real(0);
  }
  if (!stochastic) return rowwise_combine(x0_hat, a, eps, c);
  return rowwise_combine(x0_hat, a, eps, c, &noise, &e);
}

Tensor guide(const Tensor& a, const Tensor& b, double gamma) {
  check_same_shape(a, b, "guide");
  Tensor out = Tensor::empty(a.shape(), a.name());
  const real g = static_cast<real>(gamma), h = static_cast<real>(1.0 - gamma);
  const real* pa = a.data();
  const real* pb = b.data();
  real* po = out.data();
  parallel_for(a.numel(), 2, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) po[i] = g * pa[i] + h * pb[i];
  });
  return out;
}

Var x0_loss(const Var& x0_hat, const Tensor& x0) { return smooth_l1_loss(x0_hat, x0, 1.0); }

Var velocity_loss(const Var& x0_hat, const Tensor& x0) {
  check_same_shape(x0_hat.value(), x0, "velocity_loss");
  DG_CHECK(x0.ndim() == 3 && x0.dim(1) >= 2, "velocity_loss: needs (B, M >= 2, D), got ", x0.shape().str());
  const int64_t B = x0.dim(0), M = x0.dim(1), D = x0.dim(2);
  Tensor target = Tensor::empty({B, M - 1, D}, "x0_velocity");  // (B, M-1, D)
  const real* px = x0.data();
  real* pt = target.data();
  for (int64_t b = 0; b < B; ++b)
    for (int64_t m = 0; m + 1 < M; ++m)
      for (int64_t d = 0; d < D; ++d)
        pt[(b * (M - 1) + m) * D + d] = px[(b * M + m + 1) * D + d] - px[(b * M + m) * D + d];
  const Var velocity = sub(narrow(x0_hat, 1, 1, M - 1), narrow(x0_hat, 1, 0, M - 1));  // (B, M-1, D)
  return smooth_l1_loss(velocity, target, 1.0);
}

DG_NAMESPACE_END
