// The noise schedule of the diffusion process (SPEC §2) and its respaced versions.
//
// Every table is float64, as in improved-diffusion / DSG, and converted to `real` only where a
// value multiplies a tensor: the cosine schedule's ᾱ is within 1e-7 of 1 at t = 0 and of 0 at
// t = T−1, where float32 arithmetic would lose the coefficients entirely.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct NoiseSchedule {
  // Index i = 0 … steps()−1 of this schedule. All tables have steps() entries.
  std::vector<double> betas;
  std::vector<double> alphas_cumprod;       // ᾱ_i = Π_{k≤i} (1 − β_k)
  std::vector<double> alphas_cumprod_prev;  // ᾱ_{i−1}, with ᾱ_{−1} = 1
  std::vector<double> sqrt_alphas_cumprod;
  std::vector<double> sqrt_one_minus_alphas_cumprod;
  // Posterior q(x_{i−1} | x_i, x0) = N(c1·x0 + c2·x_i, σ²_i).
  std::vector<double> posterior_mean_coef1;  // c1 = β_i √ᾱ_{i−1} / (1 − ᾱ_i)
  std::vector<double> posterior_mean_coef2;  // c2 = (1 − ᾱ_{i−1}) √α_i / (1 − ᾱ_i)
  std::vector<double> posterior_variance;    // σ²_i = β_i (1 − ᾱ_{i−1}) / (1 − ᾱ_i); σ²_0 = 0
  // log σ²_i with index 0 replaced by index 1 (σ²_0 = 0 has no log).
  std::vector<double> posterior_log_variance_clipped;
  // The timestep of the original T-step process that index i stands for; the network is always
  // called with timestep_map[i] (identity unless respaced).
  std::vector<int64_t> timestep_map;

  int64_t steps() const { return static_cast<int64_t>(betas.size()); }

  // Derives every table from β. `timestep_map` empty = identity.
  static NoiseSchedule from_betas(std::vector<double> betas, std::vector<int64_t> timestep_map = {});
};

// β_i = min(1 − ᾱ(i+1)/ᾱ(i), max_beta) with ᾱ(s) = cos²((s/T + offset)/(1 + offset) · π/2).
std::vector<double> cosine_betas(int64_t steps, double offset = 0.008, double max_beta = 0.999);
NoiseSchedule cosine_schedule(int64_t steps = 1000);

// `count` timesteps of a `steps`-step process, evenly strided from 0 to steps−1 inclusive and
// rounded (improved-diffusion's space_timesteps with one section). count = steps is all of them.
std::vector<int64_t> space_timesteps(int64_t steps, int64_t count);
// improved-diffusion's "ddimN" spacing: 0, s, 2s, … < steps for the smallest integer stride s
// that gives exactly `count` steps; an error when no stride does (e.g. 300 of 1000).
std::vector<int64_t> ddim_timesteps(int64_t steps, int64_t count);

// improved-diffusion's SpacedDiffusion: keep the timesteps `keep` (strictly increasing indices
// into `base`) and recompute β from the kept ᾱ so that ᾱ at every kept step is unchanged:
// β'_j = 1 − ᾱ_{keep[j]} / ᾱ_{keep[j−1]}, with ᾱ_{keep[−1]} = 1.
NoiseSchedule respace(const NoiseSchedule& base, const std::vector<int64_t>& keep);

DG_NAMESPACE_END
