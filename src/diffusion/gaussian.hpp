// The Gaussian diffusion math of SPEC §2 over plain tensors, shared by training and sampling.
//
// The network predicts x0. Timesteps `t` are per-sample indices into a NoiseSchedule (respaced
// schedules included; the network itself is called with schedule.timestep_map[t]). Tensors are
// (B, ...) with one timestep per leading row: x0, x_t, noise (B, M, D) in the model.
// Coefficients are looked up in float64 and applied in `real`, as the reference does.
#pragma once
#include <cstdint>
#include <vector>

#include "autograd/var.hpp"
#include "diffusion/schedule.hpp"
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// t uniform in {0 … steps−1}, one per sample.
std::vector<int64_t> sample_timesteps(int64_t batch, int64_t steps, Generator& gen);

// x_t = √ᾱ_t·x0 + √(1−ᾱ_t)·ε.   x0, noise (B, ...) -> (B, ...)
Tensor q_sample(const NoiseSchedule& s, const Tensor& x0, const std::vector<int64_t>& t, const Tensor& noise);

// μ = c1·x0 + c2·x_t of q(x_{t−1} | x_t, x0).   x0, x_t (B, ...) -> (B, ...)
Tensor posterior_mean(const NoiseSchedule& s, const Tensor& x0, const Tensor& x_t, const std::vector<int64_t>& t);
// σ²_t (fixed-small) and its clipped log.
double posterior_variance(const NoiseSchedule& s, int64_t t);
double posterior_log_variance(const NoiseSchedule& s, int64_t t);

// One ancestral step: x_{t−1} = μ(x̂0, x_t) + [t > 0]·exp(½·log σ²_t)·z, no clipping.
// x0_hat, x_t, noise (B, ...) -> (B, ...)
Tensor ddpm_step(const NoiseSchedule& s, const Tensor& x0_hat, const Tensor& x_t, const std::vector<int64_t>& t,
                 const Tensor& noise);

// ε implied by x_t and a prediction of x0: (x_t/√ᾱ_t − x̂0) / √(1/ᾱ_t − 1).
Tensor eps_from_x0(const NoiseSchedule& s, const Tensor& x_t, const std::vector<int64_t>& t, const Tensor& x0_hat);

// One DDIM step (Song et al.; improved-diffusion's ddim_sample): with ε from x̂0,
// σ = η·√((1−ᾱ_{t−1})/(1−ᾱ_t))·√(1 − ᾱ_t/ᾱ_{t−1}),
// x_{t−1} = √ᾱ_{t−1}·x̂0 + √(1−ᾱ_{t−1}−σ²)·ε + [t > 0]·σ·z.  η = 0 is deterministic (noise unused,
// may be undefined); η = 1 over all steps has the variance of ancestral DDPM.
Tensor ddim_step(const NoiseSchedule& s, const Tensor& x0_hat, const Tensor& x_t, const std::vector<int64_t>& t,
                 double eta, const Tensor& noise);

// Output-space guidance / interpolation: γ·a + (1−γ)·b. γ = 1 gives a, γ = 0 gives b.
Tensor guide(const Tensor& a, const Tensor& b, double gamma);

// The training loss: smooth L1 (δ = 1) between x̂0 and x0, mean over every element.
Var x0_loss(const Var& x0_hat, const Tensor& x0);

// The same loss on frame-to-frame differences, x̂0[:, m+1] − x̂0[:, m] against x0's (as MDM's
// velocity loss, in smooth L1). x0_loss weighs an error by its size alone, so an error that
// flips sign from one frame to the next (jitter) costs no more than a slow offset; this term
// charges it roughly twice per frame.  x0_hat, x0 (B, M, D), M ≥ 2.
Var velocity_loss(const Var& x0_hat, const Tensor& x0);

DG_NAMESPACE_END
