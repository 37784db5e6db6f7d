// The reverse process (SPEC §2): from x_T ~ N(0, I) to a sample, with a network that predicts x0.
//
// The loop knows nothing about the network: it calls an X0Predictor with x_t and the timestep
// of the original T-step process (schedule.timestep_map[i]). Samplers:
//   - ancestral DDPM over all T steps (the reference), or over a respaced subset (SpacedDiffusion);
//   - DDIM with η over a subset of steps (η = 0 deterministic; η = 1 over all steps has the
//     variance of ancestral DDPM).
// Every run draws, from the one Generator and in this order: x_T (numel of the shape), then one
// noise tensor of the same size per step (none for DDIM with η = 0). A sample is therefore a
// pure function of (seed, offset) and of the predictor.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion/schedule.hpp"
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

enum class SamplerKind { Ddpm, Ddim };
SamplerKind parse_sampler_kind(const std::string& name);  // "ddpm" | "ddim"
const char* sampler_kind_name(SamplerKind kind);

struct SamplerOptions {
  SamplerKind kind = SamplerKind::Ddpm;
  int64_t steps = 1000;  // steps walked; the base schedule's length is the reference
  double eta = 0.0;      // DDIM only
};

// The schedule a sampler walks, derived from the T-step `base`: `base` itself for all steps;
// DDPM with fewer steps: improved-diffusion's evenly strided respacing (space_timesteps);
// DDIM: the "ddimN" spacing 0, s, 2s, … when an integer stride gives exactly `steps`, the
// evenly strided respacing otherwise.
NoiseSchedule sampling_schedule(const NoiseSchedule& base, const SamplerOptions& options);

// x̂0 for every row of x_t at the (original-process) timestep `model_t`.  x_t (B, ...) -> (B, ...)
using X0Predictor = std::function<Tensor(const Tensor& x_t, int64_t model_t)>;
// Called after each step with (steps done, steps total).
using StepCallback = std::function<void(int64_t done, int64_t total)>;

// Runs the reverse process over `schedule` (from sampling_schedule) and returns x_0 of `shape`.
Tensor sample_loop(const NoiseSchedule& schedule, const SamplerOptions& options, const X0Predictor& predict,
                   const Shape& shape, Generator& gen, const StepCallback& on_step = {});

DG_NAMESPACE_END
