#include "diffusion/trainer.hpp"

#include <cstring>

#include "diffusion/condition_masks.hpp"
#include "diffusion/gaussian.hpp"

DG_NAMESPACE_BEGIN

uint64_t derive_seed(uint64_t seed, SeedStream stream) {
  const auto r = philox4x32(static_cast<uint64_t>(stream), seed);
  return (static_cast<uint64_t>(r[0]) << 32) | r[1];
}

Tensor seed_frames(const Tensor& motion, int64_t n) {
  DG_CHECK(motion.ndim() == 3 && n <= motion.dim(1), "seed_frames: need motion (B, M, D) with M >= ", n, ", got ",
           motion.describe());
  const int64_t B = motion.dim(0), M = motion.dim(1), D = motion.dim(2);
  Tensor seed = Tensor::empty({B, n, D}, "seed");  // (B, N, D)
  for (int64_t b = 0; b < B; ++b) std::memcpy(seed.data() + b * n * D, motion.data() + b * M * D, sizeof(real) * n * D);
  return seed;
}

Trainer::Trainer(Denoiser& model, AdamW& optim, Generator& rng, NoiseSchedule schedule, TrainerOptions options)
    : model_(model), optim_(optim), rng_(rng), schedule_(std::move(schedule)), options_(options) {
  DG_CHECK(schedule_.steps() <= model.config().max_timesteps, "the diffusion has ", schedule_.steps(),
           " steps but the model's timestep table only ", model.config().max_timesteps);
}

DenoiserInput Trainer::make_input(const TrainBatch& batch, Generator& gen, bool condition_dropout) const {
  const Tensor& x0 = batch.motion;  // (B, M, D)
  const int64_t B = batch.batch();
  DenoiserInput in;
  const std::vector<int64_t> t = sample_timesteps(B, schedule_.steps(), gen);
  Tensor noise = Tensor::empty(x0.shape(), "noise");  // (B, M, D)
  gen.normal(noise.data(), noise.numel());
  in.x_t = q_sample(schedule_, x0, t, noise);
  in.t.resize(t.size());
  for (size_t b = 0; b < t.size(); ++b) in.t[b] = schedule_.timestep_map[static_cast<size_t>(t[b])];
  in.style = batch.style;
  in.seed = seed_frames(x0, model_.config().n_seed);
  in.audio = batch.audio;
  in.text = batch.text;
  if (condition_dropout) {
    ConditionMasks masks = sample_condition_masks(B, options_.p_drop_style, options_.p_drop_seed, gen);
    in.style_keep = masks.style_keep;
    in.seed_keep = masks.seed_keep;
  }
  return in;
}

double Trainer::step(const TrainBatch& batch) {
  model_.train();
  const DenoiserInput in = make_input(batch, rng_, true);
  optim_.zero_grad();
  Var loss = x0_loss(model_.forward(in, rng_), batch.motion);
  const double value = loss.item();
  loss.backward();
  optim_.step();
  return value;
}

double Trainer::evaluate(const TrainBatch& batch, Generator& gen) {
  const bool was_training = model_.training();
  model_.eval();
  NoGradGuard no_grad;
  const DenoiserInput in = make_input(batch, gen, false);
  const double value = x0_loss(model_.forward(in, gen), batch.motion).item();
  model_.train(was_training);
  return value;
}

DG_NAMESPACE_END
