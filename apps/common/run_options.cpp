#include "run_options.hpp"

DG_NAMESPACE_BEGIN

TrainingRunOptions training_run_options(const Config& config) {
  const TrainConfig& tc = config.train;
  TrainingRunOptions o;
  o.optim = AdamWOptions{tc.lr, tc.beta1, tc.beta2, tc.eps, tc.weight_decay};
  o.lr_schedule = LrSchedule{parse_lr_decay(tc.lr_decay, config.source + ": train.lr_decay"), tc.lr_final / tc.lr,
                             tc.warmup_steps, tc.steps};
  o.conditions = TrainerOptions{tc.p_style_mask, tc.p_seed_mask, tc.velocity_loss};
  o.diffusion = DiffusionSpec{config.diffusion.schedule, config.diffusion.steps};
  o.ema_decay = tc.ema_decay;
  o.batch_size = tc.batch_size;
  o.seed = static_cast<uint64_t>(tc.seed);
  o.precision = parse_precision(tc.precision, config.source + ": train.precision");
  return o;
}

DG_NAMESPACE_END
