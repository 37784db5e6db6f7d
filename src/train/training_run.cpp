#include "train/training_run.hpp"

#include <algorithm>

#include "tensor/timing.hpp"

DG_NAMESPACE_BEGIN

TrainingRun::TrainingRun(const DenoiserConfig& config, const TrainingRunOptions& o, const WindowDataset& train,
                         Communicator* ranks)
    : options(o),
      init(derive_seed(o.seed, SeedStream::Init)),
      rng(derive_seed(o.seed, SeedStream::Train)),
      model(config, init),
      optim(model.named_parameters(), o.optim),
      sampler(train.size(), o.batch_size, derive_seed(o.seed, SeedStream::DataOrder)),
      trainer(model, optim, rng, o.diffusion.make(), o.conditions),
      train_(train),
      order_seed_(derive_seed(o.seed, SeedStream::DataOrder)),
      ranks_(ranks && ranks->size() > 1 ? ranks : nullptr) {
  if (ranks_) {
    batch_share(o.batch_size, ranks_->rank(), ranks_->size());  // checks that every rank gets a sample
    gradient_sum_ = std::make_unique<GradientSum>(optim, *ranks_);
  }
  if (o.ema_decay > 0) average_ = std::make_unique<WeightAverage>(model.named_parameters(), o.ema_decay);
}

TrainStep TrainingRun::step() {
  const AutocastGuard autocast(options.precision);  // the ops record it; their backward passes follow
  TrainStep s;
  optim.options().lr = options.optim.lr * options.lr_schedule.factor(optim.step_count() + 1);
  s.lr = optim.options().lr;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int64_t> ids = sampler.next_batch();  // (B,) the global batch, the same on every rank
  if (!ranks_) {
    const TrainBatch batch = train_.batch(ids);
    s.data_seconds = seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    s.loss = trainer.step(batch);
    if (average_) average_->update(optim.step_count());
    s.step_seconds = seconds_since(t1);
    return s;
  }
  const int64_t B = static_cast<int64_t>(ids.size());
  const Share share = batch_share(B, ranks_->rank(), ranks_->size());
  const std::vector<int64_t> mine(ids.begin() + share.first, ids.begin() + share.first + share.count);
  const TrainBatch batch = train_.batch(mine);  // only this rank's windows are read
  s.data_seconds = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  GradientSum& sum = *gradient_sum_;
  const double exchange0 = sum.exchange_seconds;
  const int64_t summed0 = sum.values_summed, overlapped0 = sum.values_overlapped;
  const double fraction = static_cast<double>(share.count) / static_cast<double>(B);
  sum.begin(fraction);
  s.loss = trainer.step_share(batch, {share.first, B}, &sum);
  if (average_) average_->update(optim.step_count());  // the same sums on every rank: the same average
  s.step_seconds = seconds_since(t1);
  s.exchange_seconds = sum.exchange_seconds - exchange0;
  s.overlapped = static_cast<double>(sum.values_overlapped - overlapped0) /
                 static_cast<double>(std::max<int64_t>(1, sum.values_summed - summed0));
  return s;
}

DataOrderState TrainingRun::data_order() const {
  return {train_.size(), options.batch_size, order_seed_, sampler.epoch(), sampler.cursor()};
}

namespace {
constexpr const char* kLiveWeights = "/train/weights";
}

void TrainingRun::save(const std::string& path, const std::function<void(H5File&)>& extra) {
  const AveragedWeights averaged = averaged_weights();  // the model holds the averages while it writes
  save_training_checkpoint(path, model, optim, rng, options.diffusion, data_order(), [&](H5File& f) {
    if (average_) {
      f.create_group(kLiveWeights);
      for (const auto& [name, live] : average_->other_copies()) f.write(std::string(kLiveWeights) + "/" + name, live);
      f.set_attr("/train", "ema_decay", average_->decay());
    }
    if (extra) extra(f);
  });
}

void TrainingRun::resume(const H5File& file) {
  const DataOrderState s = load_training_checkpoint(file, model, optim, rng, options.diffusion,
                                                    {train_.size(), options.batch_size, order_seed_, 0, 0});
  // The model now holds the file's /model: its averages if it kept them, which become ours,
  // and the live weights go into the model; without an average of our own they are dropped.
  if (average_) average_->reset_to_weights();
  if (file.exists(kLiveWeights)) {
    read_named_tensors(file, kLiveWeights, model_tensors(model), "live weights");
  }
  sampler.set_state(s.epoch, s.cursor);
  optim.options() = options.optim;
}

double validation_loss(Trainer& trainer, const WindowDataset& valid, int64_t batch_size, int64_t batches,
                       uint64_t seed) {
  Generator gen(derive_seed(seed, SeedStream::Validation));
  const int64_t B = std::min<int64_t>(batch_size, valid.size());
  const int64_t n = std::min<int64_t>(batches, valid.size() / B);
  double sum = 0;
  for (int64_t k = 0; k < n; ++k) {
    std::vector<int64_t> ids(static_cast<size_t>(B));
    for (int64_t i = 0; i < B; ++i) ids[static_cast<size_t>(i)] = k * B + i;
    sum += trainer.evaluate(valid.batch(ids), gen);
  }
  return sum / static_cast<double>(n);
}

DG_NAMESPACE_END
