// Data-parallel shares (train/distributed.hpp): a process holding samples [first, first + n) of
// a batch draws exactly the whole batch's timesteps, noise, condition masks and dropout for
// them, and leaves its generator where the whole batch leaves it.
#include <catch2/catch.hpp>

#include "common/test_configs.hpp"
#include "random_train_batch.hpp"
#include "diffusion/trainer.hpp"

using namespace dg;

namespace {

// Rows [first, first + n) of a batch-first tensor.
Tensor rows_of(const Tensor& t, int64_t first, int64_t n) {
  Shape s = t.shape();
  s[0] = n;
  Tensor out = Tensor::empty(s);
  out.copy_from(t.rows(first, n));
  return out;
}

TrainBatch share_of(const TrainBatch& b, int64_t first, int64_t n) {
  TrainBatch s;
  s.motion = rows_of(b.motion, first, n);
  s.audio = rows_of(b.audio, first, n);
  s.style = rows_of(b.style, first, n);
  return s;
}

}  // namespace

TEST_CASE("trainer: a batch share draws the whole batch's values for its samples, bit for bit", "[diffusion]") {
  const DenoiserConfig c = dgtest::trainable_config();  // dropout 0.1
  const int64_t B = 7;
  Generator init(3);
  Denoiser model(c, init);
  AdamW optim(model.named_parameters(), AdamWOptions{});
  Generator rng(9);
  const Trainer trainer(model, optim, rng, cosine_schedule(1000), TrainerOptions{0.4, 0.4});
  model.train();
  const TrainBatch whole = dgtest::random_train_batch(c, B, 11);

  Generator g_whole(21);
  g_whole.set_state(21, 5);  // an odd offset: shares start inside a normal pair
  const DenoiserInput all = trainer.make_input(whole, g_whole, true);
  const std::vector<real> out_all = model.forward(all, g_whole).value().to_vector();  // (B, M, D)
  const int64_t per_sample = c.n_poses * c.motion_dim;

  // Shares of 3 + 2 + 2, as rank 0, 1, 2 of 3 hold them; 45·12 values per sample (odd pairs).
  for (const auto& [first, n] : std::vector<std::pair<int64_t, int64_t>>{{0, 3}, {3, 2}, {5, 2}}) {
    INFO("share [" << first << ", " << first + n << ")");
    Generator g(21);
    g.set_state(21, 5);
    const DenoiserInput in = trainer.make_input(share_of(whole, first, n), g, true, BatchShare{first, B});
    REQUIRE(in.t == std::vector<int64_t>(all.t.begin() + first, all.t.begin() + first + n));
    CHECK(in.x_t.to_vector() == rows_of(all.x_t, first, n).to_vector());
    CHECK(in.style_keep.to_vector() == rows_of(all.style_keep, first, n).to_vector());
    CHECK(in.seed_keep.to_vector() == rows_of(all.seed_keep, first, n).to_vector());
    g.set_batch_share({first, n});
    const std::vector<real> out = model.forward(in, g).value().to_vector();
    g.set_batch_share({});
    CHECK(g.offset() == g_whole.offset());  // the next draws (e.g. the next step's) agree too
    // Each sample's output, dropout included, is the one it has in the whole batch.
    const std::vector<real> expect(out_all.begin() + first * per_sample, out_all.begin() + (first + n) * per_sample);
    REQUIRE(out.size() == expect.size());
    double worst = 0;
    for (size_t i = 0; i < out.size(); ++i) worst = std::max(worst, std::abs(static_cast<double>(out[i]) - expect[i]));
    CHECK(worst == 0);
  }
  // Masks of both kinds were drawn: the shares were tested with dropped conditions.
  double kept = 0;
  for (real v : all.style_keep.to_vector()) kept += v;
  CHECK(kept < B);
}

TEST_CASE("Generator::normal_slice is the slice of the whole call, bit for bit", "[diffusion]") {
  const int64_t total = 1203;  // odd: the last pair has one normal; several vectorised blocks
  Generator whole(4);
  whole.set_state(4, 17);
  std::vector<real> all(static_cast<size_t>(total));
  whole.normal(all.data(), total);
  for (const auto& [begin, n] : std::vector<std::pair<int64_t, int64_t>>{{0, 1203}, {1, 600}, {511, 2}, {700, 503}, {1202, 1}}) {
    INFO("[" << begin << ", " << begin + n << ")");
    Generator g(4);
    g.set_state(4, 17);
    std::vector<real> part(static_cast<size_t>(n));
    g.normal_slice(part.data(), begin, n, total);
    CHECK(part == std::vector<real>(all.begin() + begin, all.begin() + begin + n));
    CHECK(g.offset() == whole.offset());
  }
}
