// One step of diffusion training (SPEC §2–§3) on a batch of windows, and the loss on held-out
// windows. Data loading lives with the caller; this is the part that needs only the model and
// the batch tensors, so tests and benchmarks drive it with in-memory batches.
//
// A training step draws, from the one training Generator and in this order: the timesteps
// (B), the noise (B·M·D, Generator::normal), the style and seed keep-masks (B each), then the model's dropout.
// Saving that Generator's (seed, offset) with the weights and AdamW moments therefore makes a
// resumed run continue bit for bit.
#pragma once
#include <cstdint>
#include <vector>

#include "diffusion/schedule.hpp"
#include "nn/adamw.hpp"
#include "nn/denoiser.hpp"

DG_NAMESPACE_BEGIN

struct TrainBatch {
  Tensor motion;  // (B, M, D) normalised motion; its first N frames are the seed
  Tensor style;   // (B, S) one-hot emotion
  Tensor audio;   // (B, M, A) speech features
  Tensor text;    // (B, M, V) word vectors; undefined for models without text
  int64_t batch() const { return motion.dim(0); }
};

// Condition dropout (classifier-free training): the only place its rates live. dg-train sets
// them from train.p_style_mask and train.p_seed_mask; the model itself never drops a condition.
struct TrainerOptions {
  double p_drop_style = 0.1;  // independent Bernoulli rates, per sample
  double p_drop_seed = 0.1;
  // The loss: x0_loss + velocity_weight·velocity_loss (diffusion/gaussian.hpp); 0 = x0_loss alone,
  // as the reference trains.
  double velocity_weight = 0;
};

// One configured seed gives independent generators for each purpose, so that, e.g., changing
// the validation schedule never changes the initialisation or the training draws.
enum class SeedStream : uint64_t { Init = 1, Train = 2, DataOrder = 3, Validation = 4 };
uint64_t derive_seed(uint64_t seed, SeedStream stream);

// The first n frames of each window.  motion (B, M, D) -> (B, n, D)
Tensor seed_frames(const Tensor& motion, int64_t n);

// Data-parallel training (src/train/distributed.hpp): a process's batch holds the samples
// [first, first + B) of a global batch of `global` samples. Every random draw of a sample (its
// timestep, noise, condition masks and dropout) is then the one it gets in the whole batch, so
// N processes draw what one does. global = 0: the batch is the whole batch.
struct BatchShare {
  int64_t first = 0, global = 0;
};

// What a data-parallel step does with a share's gradients (src/train/distributed.hpp's
// GradientSum sums them over the processes).
class GradientExchange {
 public:
  virtual ~GradientExchange() = default;
  // During the backward pass, after each node: these parameters' gradients are complete (often
  // none; Var::backward's `ready`).
  virtual void ready(const std::vector<VarImpl*>& parameters) = 0;
  // After it: turns the share's gradients into the whole batch's and returns the whole batch's
  // loss, given the share's.
  virtual double finish(double share_loss) = 0;
};

class Trainer {
 public:
  // The model, optimizer and generator are the caller's (they go into checkpoints).
  Trainer(Denoiser& model, AdamW& optim, Generator& rng, NoiseSchedule schedule, TrainerOptions options);

  // t ~ U{0…T−1}, ε ~ N(0, I), x_t = q_sample(x0, t, ε), masks, x̂0 = G(x_t, t, c) in training
  // mode, smooth-L1(x̂0, x0), backward, AdamW. Returns the loss.
  double step(const TrainBatch& batch);

  // One process's part of a data-parallel step: make_input for its share, forward, backward
  // (telling `exchange` of each completed gradient), then `exchange->finish(loss of the share)`
  // makes the gradients and the loss the whole batch's; then AdamW. Returns the whole batch's
  // loss. step(batch) is step_share(batch, {}, nullptr).
  double step_share(const TrainBatch& share, BatchShare where, GradientExchange* exchange);

  // The same loss in eval mode (no dropout, every condition kept, no gradients), with t and ε
  // drawn from `gen` instead of the training generator, so validating never changes training.
  double evaluate(const TrainBatch& batch, Generator& gen);

  // The model input for `batch`, drawn from `gen` in this order: t (B), ε (B·M·D), x_t, then
  // with condition_dropout the style and seed keep-masks (B each, condition_masks.hpp). The
  // target is batch.motion. step() uses it with the training generator; benchmarks use it to
  // build a fixed batch.
  // With a share, `batch` is the samples [where.first, …) of the global batch and gets their
  // draws; `gen` advances as for the whole batch.
  DenoiserInput make_input(const TrainBatch& batch, Generator& gen, bool condition_dropout, BatchShare where = {}) const;

  // The loss step() minimises and evaluate() reports: x0_loss, plus options.velocity_weight ×
  // velocity_loss when that is set.  x0_hat, x0 (B, M, D)
  Var training_loss(const Var& x0_hat, const Tensor& x0) const;

  const NoiseSchedule& schedule() const { return schedule_; }
  int64_t step_count() const { return optim_.step_count(); }

 private:
  Denoiser& model_;
  AdamW& optim_;
  Generator& rng_;
  NoiseSchedule schedule_;
  TrainerOptions options_;
};

DG_NAMESPACE_END
