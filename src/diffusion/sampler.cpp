#include "diffusion/sampler.hpp"

#include "diffusion/gaussian.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

SamplerKind parse_sampler_kind(const std::string& name) {
  if (name == "ddpm") return SamplerKind::Ddpm;
  if (name == "ddim") return SamplerKind::Ddim;
  DG_FAIL("unknown sampler '", name, "' (expected ddpm or ddim)");
}

const char* sampler_kind_name(SamplerKind kind) { return kind == SamplerKind::Ddpm ? "ddpm" : "ddim"; }

namespace {
// Whether improved-diffusion's "ddimN" spacing exists: a stride s with ⌈steps/s⌉ = count.
bool has_ddim_stride(int64_t steps, int64_t count) {
  for (int64_t s = 1; s < steps; ++s)
    if ((steps + s - 1) / s == count) return true;
  return count == steps;
}
}  // namespace

NoiseSchedule sampling_schedule(const NoiseSchedule& base, const SamplerOptions& options) {
  const int64_t T = base.steps();
  DG_CHECK(options.steps >= 1 && options.steps <= T, "sampler steps must be in [1, ", T, "], got ", options.steps);
  DG_CHECK(options.eta >= 0, "DDIM eta must be >= 0, got ", options.eta);
  if (options.steps == T) return base;
  if (options.kind == SamplerKind::Ddim && has_ddim_stride(T, options.steps))
    return respace(base, ddim_timesteps(T, options.steps));
  return respace(base, space_timesteps(T, options.steps));
}

Tensor sample_loop(const NoiseSchedule& schedule, const SamplerOptions& options, const X0Predictor& predict,
                   const Shape& shape, Generator& gen, const StepCallback& on_step) {
  const int64_t S = schedule.steps();
  DG_CHECK(S >= 1 && static_cast<int64_t>(schedule.timestep_map.size()) == S,
           "sample_loop: schedule without a timestep map");
  DG_CHECK(shape.ndim() >= 1 && shape[0] >= 1, "sample_loop: shape must be (B, ...), got ", shape.str());
  const bool draws_noise = options.kind == SamplerKind::Ddpm || options.eta > 0;

  Tensor x = Tensor::empty(shape, "x_t");  // (B, ...) x_T ~ N(0, I)
  gen.normal(x.data(), x.numel());
  Tensor noise;  // (B, ...) drawn at every step, used where t > 0 (as improved-diffusion does)
  if (draws_noise) noise = Tensor::empty(shape, "noise");
  std::vector<int64_t> t(static_cast<size_t>(shape[0]));
  for (int64_t i = S - 1; i >= 0; --i) {
    const Tensor x0_hat = predict(x, schedule.timestep_map[static_cast<size_t>(i)]);
    DG_CHECK(x0_hat.shape() == shape, "sample_loop: the predictor returned ", x0_hat.describe(), " for x_t ",
             shape.str());
    std::fill(t.begin(), t.end(), i);
    if (draws_noise) gen.normal(noise.data(), noise.numel());
    x = options.kind == SamplerKind::Ddpm ? ddpm_step(schedule, x0_hat, x, t, noise)
                                          : ddim_step(schedule, x0_hat, x, t, options.eta, noise);
    if (on_step) on_step(S - i, S);
  }
  return x;
}

DG_NAMESPACE_END
