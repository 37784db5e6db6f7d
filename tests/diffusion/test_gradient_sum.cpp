// Data-parallel gradient sums (train/distributed.hpp GradientSum) overlapped with the backward
// pass: buckets start during it, in one fixed order (last bucket first), each value once, and
// the step they give equals one process's step on the whole batch.
#include <catch2/catch.hpp>

#include "common/test_configs.hpp"
#include "random_train_batch.hpp"
#include "diffusion/trainer.hpp"
#include "train/distributed.hpp"

using namespace dg;

namespace {

// `ranks` ranks that all hold this rank's values: a sum multiplies by the rank count. Records
// each started sum and whether the backward pass was still running when it started.
class IdenticalRanks final : public Communicator {
 public:
  explicit IdenticalRanks(int ranks) : ranks_(ranks) {}
  int rank() const override { return 0; }
  int size() const override { return ranks_; }
  void start_sum(float* buffer, int64_t n) override { started.push_back({buffer, n, in_backward}); }
  void progress() override { ++progress_calls; }
  void finish_sums() override {
    for (Started& s : started)
      if (!s.finished) {
        for (int64_t i = 0; i < s.n; ++i) s.buffer[i] *= static_cast<float>(ranks_);
        s.finished = true;
      }
  }
  void sum(double* values, int64_t n) override {
    for (int64_t i = 0; i < n; ++i) values[i] *= ranks_;
  }
  bool same_on_all(uint64_t) override { return true; }
  void barrier() override {}
  [[noreturn]] void abort(int code) override { std::exit(code); }

  struct Started {
    float* buffer;
    int64_t n;
    bool during_backward;
    bool finished = false;
  };
  std::vector<Started> started;
  bool in_backward = true;  // until finish() is reached
  int64_t progress_calls = 0;

 private:
  int ranks_;
};

// Tells the fake ranks when the backward pass is over (GradientSum::finish is called after it).
class Watched final : public GradientExchange {
 public:
  Watched(GradientSum& sum, IdenticalRanks& ranks) : sum_(sum), ranks_(ranks) {}
  void ready(const std::vector<VarImpl*>& p) override { sum_.ready(p); }
  double finish(double loss) override {
    ranks_.in_backward = false;
    return sum_.finish(loss);
  }

 private:
  GradientSum& sum_;
  IdenticalRanks& ranks_;
};

}  // namespace

TEST_CASE("data-parallel: gradient buckets are summed during the backward pass, last first, into one process's step",
          "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();
  const TrainBatch batch = dgtest::random_train_batch(c, 4, 31);

  // One process, the whole batch.
  Generator init_a(3), rng_a(9);
  Denoiser model_a(c, init_a);
  AdamW optim_a(model_a.named_parameters(), AdamWOptions{});
  Trainer trainer_a(model_a, optim_a, rng_a, cosine_schedule(1000), TrainerOptions{0.2, 0.2});
  const double loss_a = trainer_a.step(batch);

  // The same batch as "rank 0 of 2 identical ranks": each rank's gradient is scaled by 1/2 and
  // the sum doubles it, exactly (powers of two), so the step must be equal bit for bit.
  Generator init_b(3), rng_b(9);
  Denoiser model_b(c, init_b);
  AdamW optim_b(model_b.named_parameters(), AdamWOptions{});
  Trainer trainer_b(model_b, optim_b, rng_b, cosine_schedule(1000), TrainerOptions{0.2, 0.2});
  IdenticalRanks ranks(2);
  GradientSum sum(optim_b, ranks, 4096);  // small buckets: many of them
  Watched watched(sum, ranks);
  sum.begin(0.5);
  const double loss_b = trainer_b.step_share(batch, {}, &watched);

  CHECK(loss_b == loss_a);
  int64_t parameters = 0;
  for (const AdamW::Slot& s : optim_b.slots()) parameters += s.param.value().numel();
  const std::vector<IdenticalRanks::Started>& started = ranks.started;
  REQUIRE(started.size() >= 5);
  int64_t summed = 0, during = 0;
  for (size_t i = 0; i < started.size(); ++i) {
    summed += started[i].n;
    if (started[i].during_backward) during += started[i].n;
    if (i > 0) CHECK(started[i].buffer + started[i].n == started[i - 1].buffer);  // contiguous, last first
  }
  CHECK(summed == parameters);  // every value once
  CHECK(sum.values_summed == parameters);
  CHECK(sum.values_overlapped == during);
  CHECK(during > parameters / 4);  // a good part starts before the backward pass ends
  CHECK(ranks.progress_calls > static_cast<int64_t>(started.size()));

  for (size_t i = 0; i < optim_a.slots().size(); ++i) {
    INFO(optim_a.slots()[i].name);
    CHECK(optim_b.slots()[i].param.value().to_vector() == optim_a.slots()[i].param.value().to_vector());
  }
}
