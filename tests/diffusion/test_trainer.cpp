// The training step end to end on a tiny model: exact resume and a loss that falls.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "common/random_tensor.hpp"
#include "diffusion/gaussian.hpp"
#include "diffusion/train_checkpoint.hpp"
#include "diffusion/trainer.hpp"
#include "diffusion/window_sampler.hpp"
#include "common/test_configs.hpp"

using namespace dg;
namespace fs = std::filesystem;

namespace {


// W windows with a learnable structure: each style sets an amplitude and a posture offset,
// and the speech feature drives a part of the motion.
struct ToyData {
  Tensor motion, style, audio;  // (W, M, D), (W, S), (W, M, A)
  ToyData(const DenoiserConfig& c, int64_t W) {
    const int64_t M = c.n_poses, D = c.motion_dim, A = c.audio_dim, S = c.style_dim();
    motion = Tensor::empty({W, M, D});
    style = Tensor::zeros({W, S});
    audio = Tensor::empty({W, M, A});
    for (int64_t w = 0; w < W; ++w) {
      const int64_t s = w % S;
      style[w * S + s] = 1;
      const double phase = 0.37 * static_cast<double>(w);
      for (int64_t m = 0; m < M; ++m) {
        for (int64_t a = 0; a < A; ++a)
          audio[(w * M + m) * A + a] = static_cast<real>(std::sin(0.2 * m * (a + 1) + phase));
        for (int64_t d = 0; d < D; ++d)
          motion[(w * M + m) * D + d] = static_cast<real>(
              (0.5 + 0.5 * s) * std::sin(0.25 * m + 0.5 * d + phase) + 0.3 * (s - 1) +
              0.5 * audio[(w * M + m) * A + d % A]);
      }
    }
  }
  TrainBatch batch(const std::vector<int64_t>& ids) const {
    const int64_t B = static_cast<int64_t>(ids.size());
    TrainBatch b;
    b.motion = Tensor::empty({B, motion.dim(1), motion.dim(2)});
    b.style = Tensor::empty({B, style.dim(1)});
    b.audio = Tensor::empty({B, audio.dim(1), audio.dim(2)});
    for (int64_t i = 0; i < B; ++i) {
      b.motion.rows(i, 1).copy_from(motion.rows(ids[static_cast<size_t>(i)], 1));
      b.style.rows(i, 1).copy_from(style.rows(ids[static_cast<size_t>(i)], 1));
      b.audio.rows(i, 1).copy_from(audio.rows(ids[static_cast<size_t>(i)], 1));
    }
    return b;
  }
};

// A model, its optimizer, its generator and the data order: everything a run owns.
struct Run {
  Generator init, rng;
  Denoiser model;
  AdamW optim;
  WindowSampler sampler;
  Trainer trainer;
  Run(const DenoiserConfig& c, int64_t windows, int64_t batch, double lr, uint64_t seed)
      : init(seed),
        rng(seed + 1000),
        model(c, init),
        optim(model.named_parameters(), AdamWOptions{lr, 0.9, 0.999, 1e-8, 0.0}),
        sampler(windows, batch, seed + 2000),
        trainer(model, optim, rng, cosine_schedule(1000), TrainerOptions{0.1, 0.1}) {}
  double step(const ToyData& data) { return trainer.step(data.batch(sampler.next_batch())); }
  DataOrderState order() const {
    return {40, 8, 2007, sampler.epoch(), sampler.cursor()};
  }
};

}  // namespace

TEST_CASE("trainer: 20 steps straight equal 10 + checkpoint + resume + 10, bit for bit", "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();
  const ToyData data(c, 40);  // 5 batches of 8 per epoch: the run crosses epoch boundaries
  std::vector<double> straight;
  Run a(c, 40, 8, 1e-3, 7);
  for (int i = 0; i < 20; ++i) straight.push_back(a.step(data));

  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_tmp";
  fs::create_directories(dir);
  const std::string path = (dir / "resume_test.h5").string();
  std::vector<double> resumed;
  {
    Run b(c, 40, 8, 1e-3, 7);
    for (int i = 0; i < 10; ++i) resumed.push_back(b.step(data));
    save_training_checkpoint(path, b.model, b.optim, b.rng, DiffusionSpec{}, b.order());
  }
  // A fresh process: a different initialisation and generator, overwritten by the checkpoint.
  Run r(c, 40, 8, 1e-3, 99);
  {
    H5File f(path, H5File::Mode::Read);
    CHECK(read_diffusion_spec(f) == DiffusionSpec{"cosine", 1000});
    const DataOrderState s = load_training_checkpoint(f, r.model, r.optim, r.rng, DiffusionSpec{}, {40, 8, 2007, 0, 0});
    r.sampler = WindowSampler(40, 8, 2007);
    r.sampler.set_state(s.epoch, s.cursor);
    CHECK(r.optim.step_count() == 10);
    CHECK_THROWS_WITH(load_training_checkpoint(f, r.model, r.optim, r.rng, DiffusionSpec{}, {41, 8, 2007, 0, 0}),
                      Catch::Contains("n_windows = 40"));
    CHECK_THROWS_WITH(load_training_checkpoint(f, r.model, r.optim, r.rng, DiffusionSpec{"cosine", 100}, {40, 8, 2007, 0, 0}),
                      Catch::Contains("1000-step cosine") && Catch::Contains("diffusion.steps = 100"));
    // The failed attempt restored the same state again before checking; reload to be sure.
    load_training_checkpoint(f, r.model, r.optim, r.rng, DiffusionSpec{}, {40, 8, 2007, 0, 0});
  }
  for (int i = 0; i < 10; ++i) resumed.push_back(r.step(data));
  REQUIRE(resumed.size() == straight.size());
  for (size_t i = 0; i < straight.size(); ++i) CHECK(resumed[i] == straight[i]);
  const auto pa = a.model.named_parameters(), pr = r.model.named_parameters();
  REQUIRE(pa.size() == pr.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    INFO(pa[i].first);
    CHECK(pa[i].second.value().to_vector() == pr[i].second.value().to_vector());
  }
  for (size_t i = 0; i < a.optim.slots().size(); ++i)
    CHECK(a.optim.slots()[i].exp_avg_sq.to_vector() == r.optim.slots()[i].exp_avg_sq.to_vector());
  CHECK(a.rng.offset() == r.rng.offset());
  fs::remove(path);
}

TEST_CASE("trainer: a small model halves its training loss", "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();
  const ToyData data(c, 64);
  Run run(c, 64, 16, 3e-3, 1);
  const int steps = 80;
  std::vector<double> losses;
  for (int i = 0; i < steps; ++i) losses.push_back(run.step(data));
  auto mean = [&](int from, int to) {
    double s = 0;
    for (int i = from; i < to; ++i) s += losses[static_cast<size_t>(i)];
    return s / (to - from);
  };
  const double start = mean(0, 10), end = mean(steps - 20, steps);
  INFO("loss " << start << " -> " << end);
  CHECK(std::isfinite(end));
  CHECK(end <= 0.5 * start);
  // Validation leaves the training generator alone and is repeatable.
  const uint64_t offset = run.rng.offset();
  Generator v1(5), v2(5);
  const TrainBatch b = data.batch({0, 1, 2, 3});
  CHECK(run.trainer.evaluate(b, v1) == run.trainer.evaluate(b, v2));
  CHECK(run.rng.offset() == offset);
  CHECK(run.model.training());
}

TEST_CASE("trainer: the seed is the first frames of each window", "[diffusion]") {
  Tensor m = Tensor::empty({2, 4, 3});
  for (int64_t i = 0; i < m.numel(); ++i) m[i] = static_cast<real>(i);
  const Tensor s = seed_frames(m, 2);
  REQUIRE(s.shape() == Shape({2, 2, 3}));
  CHECK(s[0] == 0);
  CHECK(s[5] == 5);
  CHECK(s[6] == 12);  // window 1 starts at 4·3
  CHECK(s[11] == 17);
}

TEST_CASE("trainer: condition dropout is drawn once, by make_input, at the trainer's rates", "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();
  const ToyData data(c, 400);
  Generator init(1), rng(2);
  Denoiser model(c, init);
  AdamW optim(model.named_parameters(), AdamWOptions{});
  Trainer trainer(model, optim, rng, cosine_schedule(1000), TrainerOptions{0.25, 0.5});
  std::vector<int64_t> ids(400);
  for (int64_t i = 0; i < 400; ++i) ids[static_cast<size_t>(i)] = i;
  const TrainBatch batch = data.batch(ids);
  Generator a(7);
  const DenoiserInput in = trainer.make_input(batch, a, true);
  REQUIRE(in.style_keep.shape() == Shape({400}));
  REQUIRE(in.seed_keep.shape() == Shape({400}));
  double style_dropped = 0, seed_dropped = 0;
  for (int64_t i = 0; i < 400; ++i) {
    style_dropped += in.style_keep[i] == 0;
    seed_dropped += in.seed_keep[i] == 0;
  }
  // Binomial(400, p): four standard deviations are 35 and 40 samples.
  CHECK(std::abs(style_dropped - 100) < 35);
  CHECK(std::abs(seed_dropped - 200) < 40);
  // The masks come after t and ε from the same stream: without them the draws are a prefix.
  Generator b(7);
  const DenoiserInput plain = trainer.make_input(batch, b, false);
  CHECK(!plain.style_keep.defined());
  CHECK(!plain.seed_keep.defined());
  CHECK(plain.t == in.t);
  CHECK(plain.x_t.to_vector() == in.x_t.to_vector());
  CHECK(b.offset() < a.offset());
  // The model draws nothing of its own: in training mode, without masks, every condition is
  // kept, exactly as with all-ones masks (dropout off so that the two calls can be compared).
  DenoiserConfig no_dropout = c;
  no_dropout.dropout = 0;
  Generator init2(1);
  Denoiser m2(no_dropout, init2);
  m2.train();
  DenoiserInput ones = plain;
  ones.style_keep = Tensor::full(Shape{400}, 1);
  ones.seed_keep = Tensor::full(Shape{400}, 1);
  NoGradGuard ng;
  Generator g1(3), g2(3);
  CHECK(m2.forward(plain, g1).value().to_vector() == m2.forward(ones, g2).value().to_vector());
  CHECK(g1.offset() == g2.offset());
}

TEST_CASE("trainer: train.velocity_loss adds the weighted frame-difference term to the loss it reports", "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();
  const ToyData data(c, 8);
  const TrainBatch batch = data.batch({0, 1, 2, 3, 4, 5, 6, 7});
  Generator init(1), rng(2);
  Denoiser model(c, init);
  AdamW optim(model.named_parameters(), AdamWOptions{});
  Trainer plain(model, optim, rng, cosine_schedule(1000), TrainerOptions{0.1, 0.1, 0.0});
  Trainer weighted(model, optim, rng, cosine_schedule(1000), TrainerOptions{0.1, 0.1, 3.0});
  Var x0_hat = Var::parameter(dgtest::random_normal(batch.motion.shape(), 5));  // any prediction
  const double x0 = x0_loss(x0_hat, batch.motion).item();
  const double velocity = velocity_loss(x0_hat, batch.motion).item();
  REQUIRE(velocity > 0.01);
  CHECK(plain.training_loss(x0_hat, batch.motion).item() == Approx(x0).epsilon(1e-6));
  CHECK(weighted.training_loss(x0_hat, batch.motion).item() == Approx(x0 + 3.0 * velocity).epsilon(1e-6));
  // evaluate() reports the same objective: the weighted one is larger on an untrained model.
  Generator v1(9), v2(9);
  CHECK(weighted.evaluate(batch, v1) > plain.evaluate(batch, v2));
}
