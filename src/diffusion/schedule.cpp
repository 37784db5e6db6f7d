#include "diffusion/schedule.hpp"

#include <algorithm>
#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

NoiseSchedule NoiseSchedule::from_betas(std::vector<double> betas, std::vector<int64_t> timestep_map) {
  const size_t n = betas.size();
  DG_CHECK(n >= 1, "a noise schedule needs at least one step");
  for (size_t i = 0; i < n; ++i)
    DG_CHECK(betas[i] > 0 && betas[i] <= 1, "beta_", i, " = ", betas[i], " is outside (0, 1]");
  if (timestep_map.empty()) {
    timestep_map.resize(n);
    for (size_t i = 0; i < n; ++i) timestep_map[i] = static_cast<int64_t>(i);
  }
  DG_CHECK(timestep_map.size() == n, "timestep_map has ", timestep_map.size(), " entries for ", n, " betas");

  NoiseSchedule s;
  s.betas = std::move(betas);
  s.timestep_map = std::move(timestep_map);
  s.alphas_cumprod.resize(n);
  s.alphas_cumprod_prev.resize(n);
  double prod = 1.0;
  for (size_t i = 0; i < n; ++i) {
    s.alphas_cumprod_prev[i] = prod;
    prod *= 1.0 - s.betas[i];
    s.alphas_cumprod[i] = prod;
  }
  s.sqrt_alphas_cumprod.resize(n);
  s.sqrt_one_minus_alphas_cumprod.resize(n);
  s.posterior_mean_coef1.resize(n);
  s.posterior_mean_coef2.resize(n);
  s.posterior_variance.resize(n);
  s.posterior_log_variance_clipped.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double ac = s.alphas_cumprod[i], acp = s.alphas_cumprod_prev[i], beta = s.betas[i];
    s.sqrt_alphas_cumprod[i] = std::sqrt(ac);
    s.sqrt_one_minus_alphas_cumprod[i] = std::sqrt(1.0 - ac);
    s.posterior_mean_coef1[i] = beta * std::sqrt(acp) / (1.0 - ac);
    s.posterior_mean_coef2[i] = (1.0 - acp) * std::sqrt(1.0 - beta) / (1.0 - ac);
    s.posterior_variance[i] = beta * (1.0 - acp) / (1.0 - ac);
  }
  // σ²_0 = 0 exactly; its log is clipped to that of step 1 (a one-step schedule keeps log β_0,
  // the only finite choice; it is never used because the last step adds no noise).
  const double log_first = n > 1 ? std::log(s.posterior_variance[1]) : std::log(s.betas[0]);
  s.posterior_log_variance_clipped[0] = log_first;
  for (size_t i = 1; i < n; ++i) s.posterior_log_variance_clipped[i] = std::log(s.posterior_variance[i]);
  return s;
}

std::vector<double> cosine_betas(int64_t steps, double offset, double max_beta) {
  DG_CHECK(steps >= 1, "the cosine schedule needs steps >= 1, got ", steps);
  const auto alpha_bar = [&](double s) {
    const double c = std::cos((s / static_cast<double>(steps) + offset) / (1.0 + offset) * M_PI / 2.0);
    return c * c;
  };
  std::vector<double> betas(static_cast<size_t>(steps));
  for (int64_t i = 0; i < steps; ++i)
    betas[static_cast<size_t>(i)] = std::min(1.0 - alpha_bar(static_cast<double>(i + 1)) / alpha_bar(static_cast<double>(i)), max_beta);
  return betas;
}

NoiseSchedule cosine_schedule(int64_t steps) { return NoiseSchedule::from_betas(cosine_betas(steps)); }

std::vector<int64_t> space_timesteps(int64_t steps, int64_t count) {
  DG_CHECK(count >= 1 && count <= steps, "cannot keep ", count, " of ", steps, " diffusion steps");
  if (count == 1) return {0};
  // Evenly from 0 to steps−1, accumulating the stride and rounding half to even exactly as
  // Python's round() does in the reference, so the kept steps are the same ones.
  const double stride = static_cast<double>(steps - 1) / static_cast<double>(count - 1);
  std::vector<int64_t> keep(static_cast<size_t>(count));
  double pos = 0.0;
  for (int64_t j = 0; j < count; ++j, pos += stride)
    keep[static_cast<size_t>(j)] = static_cast<int64_t>(std::nearbyint(pos));
  return keep;
}

std::vector<int64_t> ddim_timesteps(int64_t steps, int64_t count) {
  DG_CHECK(count >= 1 && count <= steps, "cannot keep ", count, " of ", steps, " diffusion steps");
  // The smallest stride s whose range(0, steps, s) has exactly `count` entries.
  for (int64_t stride = 1; stride <= steps; ++stride) {
    if ((steps + stride - 1) / stride != count) continue;
    std::vector<int64_t> keep;
    for (int64_t t = 0; t < steps; t += stride) keep.push_back(t);
    return keep;
  }
  DG_FAIL("no integer stride gives exactly ", count, " of ", steps, " steps for DDIM spacing; use even spacing");
}

NoiseSchedule respace(const NoiseSchedule& base, const std::vector<int64_t>& keep) {
  DG_CHECK(!keep.empty(), "respace: no timesteps kept");
  std::vector<double> betas;
  std::vector<int64_t> map;
  double last = 1.0;
  int64_t previous = -1;
  for (int64_t k : keep) {
    DG_CHECK(k > previous && k < base.steps(), "respace: kept timesteps must increase within [0, ", base.steps(),
             "), got ", k, " after ", previous);
    const double ac = base.alphas_cumprod[static_cast<size_t>(k)];
    betas.push_back(1.0 - ac / last);
    map.push_back(base.timestep_map[static_cast<size_t>(k)]);
    last = ac;
    previous = k;
  }
  return NoiseSchedule::from_betas(std::move(betas), std::move(map));
}

DG_NAMESPACE_END
