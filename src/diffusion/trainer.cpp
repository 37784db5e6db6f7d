#include "diffusion/trainer.hpp"

#include <algorithm>
#include <cstring>

#include "autograd/ops.hpp"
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

namespace {
// Entries [first, first + n) of a (global,) tensor.
Tensor share_of(const Tensor& all, int64_t first, int64_t n) {
  Tensor part = Tensor::empty({n}, all.name());  // (n,)
  std::copy(all.data() + first, all.data() + first + n, part.data());
  return part;
}
}  // namespace

DenoiserInput Trainer::make_input(const TrainBatch& batch, Generator& gen, bool condition_dropout,
                                  BatchShare where) const {
  const Tensor& x0 = batch.motion;  // (B, M, D) the share's samples
  const int64_t B = batch.batch();
  const int64_t global = where.global > 0 ? where.global : B, first = where.first;
  DG_CHECK(first >= 0 && first + B <= global, "make_input: samples [", first, ", ", first + B,
           ") are not inside a batch of ", global);
  DenoiserInput in;
  // The whole batch's timesteps and masks are drawn (a few values per sample) and the share's
  // taken; its noise (most of the draws) is drawn for the share only.
  const std::vector<int64_t> t_all = sample_timesteps(global, schedule_.steps(), gen);
  const std::vector<int64_t> t(t_all.begin() + first, t_all.begin() + first + B);
  Tensor noise = Tensor::empty(x0.shape(), "noise");  // (B, M, D)
  if (global == B) {
    gen.normal(noise.data(), noise.numel());
  } else {
    const int64_t per_sample = x0.numel() / B;
    gen.normal_slice(noise.data(), first * per_sample, noise.numel(), global * per_sample);
  }
  in.x_t = q_sample(schedule_, x0, t, noise);
  in.t.resize(t.size());
  for (size_t b = 0; b < t.size(); ++b) in.t[b] = schedule_.timestep_map[static_cast<size_t>(t[b])];
  in.style = batch.style;
  in.seed = seed_frames(x0, model_.config().n_seed);
  in.audio = batch.audio;
  in.text = batch.text;
  if (condition_dropout) {
    ConditionMasks masks = sample_condition_masks(global, options_.p_drop_style, options_.p_drop_seed, gen);
    in.style_keep = global == B ? masks.style_keep : share_of(masks.style_keep, first, B);
    in.seed_keep = global == B ? masks.seed_keep : share_of(masks.seed_keep, first, B);
  }
  return in;
}

double Trainer::step(const TrainBatch& batch) { return step_share(batch, {}, nullptr); }

Var Trainer::training_loss(const Var& x0_hat, const Tensor& x0) const {
  Var loss = x0_loss(x0_hat, x0);
  if (options_.velocity_weight > 0)
    loss = add(loss, mul(velocity_loss(x0_hat, x0), static_cast<real>(options_.velocity_weight)));
  return loss;
}

double Trainer::step_share(const TrainBatch& share, BatchShare where, GradientExchange* exchange) {
  model_.train();
  const DenoiserInput in = make_input(share, rng_, true, where);
  optim_.zero_grad();
  // The dropout masks of the forward pass index the whole batch (tensor/rng.hpp); the backward
  // pass regenerates them from the masks it recorded.
  rng_.set_batch_share({where.first, where.global > 0 ? share.batch() : 0});
  Var x0_hat = model_.forward(in, rng_);
  rng_.set_batch_share({});
  Var loss = training_loss(x0_hat, share.motion);
  double value = loss.item();
  if (exchange) {
    loss.backward([exchange](const std::vector<VarImpl*>& done) { exchange->ready(done); });
    value = exchange->finish(value);
  } else {
    loss.backward();
  }
  optim_.step();
  return value;
}

double Trainer::evaluate(const TrainBatch& batch, Generator& gen) {
  const bool was_training = model_.training();
  model_.eval();
  NoGradGuard no_grad;
  const DenoiserInput in = make_input(batch, gen, false);
  const double value = training_loss(model_.forward(in, gen), batch.motion).item();
  model_.train(was_training);
  return value;
}

DG_NAMESPACE_END
