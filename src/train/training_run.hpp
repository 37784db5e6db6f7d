// One training run's moving parts, made from one seed: the model, AdamW, the training
// generator, the data order over the train split and the trainer; and the step that takes the
// next batch of that order. dg-train drives it (with its progress, log and checkpoints around
// it) and `dg-bench train` times it, so the two measure the same loop.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "autograd/autocast.hpp"
#include "diffusion/train_checkpoint.hpp"
#include "diffusion/trainer.hpp"
#include "diffusion/window_sampler.hpp"
#include "nn/lr_schedule.hpp"
#include "nn/weight_average.hpp"
#include "train/distributed.hpp"
#include "train/window_dataset.hpp"

DG_NAMESPACE_BEGIN

struct TrainingRunOptions {
  AdamWOptions optim;
  LrSchedule lr_schedule;     // each step's rate is optim.lr × lr_schedule.factor(step)
  TrainerOptions conditions;  // condition dropout rates
  DiffusionSpec diffusion;
  int64_t batch_size = 300;
  uint64_t seed = 0;  // split by derive_seed into initialisation, training draws and data order
  // > 0: keep an exponential moving average of the weights with this decay (nn/weight_average.hpp);
  // checkpoints then hold it as the model and the live weights beside it.
  double ema_decay = 0;
  Precision precision = Precision::Float32;  // of the training step's Linear products (autograd/autocast.hpp)
};

struct TrainStep {
  double loss = 0;
  double lr = 0;            // the rate this step used
  double data_seconds = 0;  // gathering the batch from the dataset
  double step_seconds = 0;  // Trainer::step: noising, masks, forward, backward, AdamW
  // Data-parallel runs only, parts of step_seconds (train/distributed.hpp GradientSum):
  double exchange_seconds = 0;  // after the backward pass: waiting for the slowest rank and the sums
  double overlapped = 0;        // the share of the gradient whose sum started during the backward pass
};

class TrainingRun {
 public:
  // `train` must outlive the run and hold at least batch_size windows. With a communicator of
  // more than one rank (it must outlive the run) the run is this rank's part of a data-parallel
  // run: every rank makes the same model (same seed) and steps its share of each batch
  // (train/distributed.hpp); it reads only its share's windows.
  TrainingRun(const DenoiserConfig& model, const TrainingRunOptions& options, const WindowDataset& train,
              Communicator* ranks = nullptr);

  // The next batch of the data order, one trainer step at the schedule's rate for that step.
  TrainStep step();

  // Checkpoints hold the weights, AdamW, the generator and the data order (train_checkpoint.hpp).
  // With a weight average, /model holds the averages (what every sampler reads) and
  // /train/weights/<name> the live weights that training continues from.
  void save(const std::string& path, const std::function<void(H5File&)>& extra = {});
  // Restores all of that from `file`; AdamW then uses this run's options (e.g. another lr). A
  // run with a weight average resumed from a checkpoint without one starts its average at the
  // resumed weights; a run without one resumed from a checkpoint with one continues from the live
  // weights (the averages are dropped).
  void resume(const H5File& file);

  // While it lives the model holds the averaged weights (for validation and checkpoints); a
  // no-op without a weight average.
  class AveragedWeights {
   public:
    explicit AveragedWeights(WeightAverage* a) : a_(a) { if (a_) a_->swap(); }
    ~AveragedWeights() { if (a_) a_->swap(); }
    AveragedWeights(const AveragedWeights&) = delete;
    AveragedWeights& operator=(const AveragedWeights&) = delete;

   private:
    WeightAverage* a_;
  };
  AveragedWeights averaged_weights() { return AveragedWeights(average_.get()); }
  const WeightAverage* weight_average() const { return average_.get(); }
  DataOrderState data_order() const;

  const TrainingRunOptions options;
  Generator init, rng;
  Denoiser model;
  AdamW optim;
  WindowSampler sampler;
  Trainer trainer;

 private:
  const WindowDataset& train_;
  uint64_t order_seed_;
  Communicator* ranks_;
  std::unique_ptr<GradientSum> gradient_sum_;  // with more than one rank
  std::unique_ptr<WeightAverage> average_;     // with options.ema_decay > 0
};

// The mean loss over the first `batches` batches of `valid` (batch_size windows each, fewer
// when the split is small), with the same (t, ε) every time, drawn from `seed`'s validation
// stream, so that values are comparable across steps.
double validation_loss(Trainer& trainer, const WindowDataset& valid, int64_t batch_size, int64_t batches,
                       uint64_t seed);

DG_NAMESPACE_END
