// Whole-file sampling with a model trained briefly on smooth synthetic motion: the clip borders
// (seed chaining, root snapping, crossfade) must not jump more than the motion itself moves
// from frame to frame; and the sequence has the requested length for any duration.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "common/test_configs.hpp"
#include "diffusion/sequence_sampler.hpp"
#include "diffusion/trainer.hpp"

using namespace dg;

namespace {

DenoiserConfig small_config() {
  DenoiserConfig c = dgtest::small_clip_config(9, 4);
  c.dropout = 0.0;
  c.styles = {"A", "B"};
  return c;
}

// A long smooth recording: speech features are slow sinusoids, the motion follows them plus a
// style-dependent posture; dims 0–2 (the root) wander slowly.  audio (F, A), motion (F, D)
struct Recording {
  int64_t F, D, A;
  std::vector<real> audio, motion;
  Recording(const DenoiserConfig& c, int64_t frames, int style) : F(frames), D(c.motion_dim), A(c.audio_dim) {
    audio.resize(F * A);
    motion.resize(F * D);
    for (int64_t f = 0; f < F; ++f) {
      for (int64_t a = 0; a < A; ++a) audio[f * A + a] = static_cast<real>(std::sin(0.045 * f * (a + 1) + a));
      for (int64_t d = 0; d < D; ++d)
        motion[f * D + d] = static_cast<real>(0.6 * std::sin(0.03 * f + 0.7 * d) + 0.5 * audio[f * A + d % A] +
                                              0.4 * (style == 0 ? 1 : -1));
    }
  }
};

double delta(const Tensor& x, int64_t r) {  // |x[r+1] − x[r]|₂
  const int64_t D = x.dim(1);
  double s = 0;
  for (int64_t d = 0; d < D; ++d) {
    const double v = x[(r + 1) * D + d] - x[r * D + d];
    s += v * v;
  }
  return std::sqrt(s);
}

struct Trained {
  Generator init{3}, rng{4};
  Denoiser model;
  AdamW optim;
  Trained()
      : model(small_config(), init), optim(model.named_parameters(), AdamWOptions{3e-3, 0.9, 0.999, 1e-8, 0.0}) {
    const DenoiserConfig& c = model.config();
    const Recording recs[2] = {Recording(c, 1200, 0), Recording(c, 1200, 1)};
    Trainer trainer(model, optim, rng, cosine_schedule(1000), TrainerOptions{});
    const int64_t B = 8, M = c.n_poses, D = c.motion_dim, A = c.audio_dim;
    Generator pick(5);
    for (int step = 0; step < 150; ++step) {
      TrainBatch b;
      b.motion = Tensor::empty(Shape{B, M, D});
      b.audio = Tensor::empty(Shape{B, M, A});
      b.style = Tensor::zeros(Shape{B, 2});
      for (int64_t i = 0; i < B; ++i) {
        const int s = static_cast<int>(i % 2);
        const int64_t start = static_cast<int64_t>(pick.next_below(1200 - M));
        std::copy_n(recs[s].motion.data() + start * D, M * D, b.motion.data() + i * M * D);
        std::copy_n(recs[s].audio.data() + start * A, M * A, b.audio.data() + i * M * A);
        b.style[i * 2 + s] = 1;
      }
      trainer.step(b);
    }
    model.eval();
  }
};

Trained& trained() {
  static Trained t;  // trained once for the test cases of this file
  return t;
}

// `first_seed` undefined: clip 0 starts from zeros (the reference).
Tensor sample_frames(const Denoiser& model, int64_t frames, Crossfade fade, uint64_t seed, int64_t steps = 10,
                     const Tensor& first_seed = {}) {
  const DenoiserConfig& c = model.config();
  const Recording rec(c, frames, 0);
  SequenceCondition cond;
  cond.audio = Tensor::from(Shape{frames, c.audio_dim}, rec.audio);
  cond.style = Tensor::zeros(Shape{2});
  cond.style[0] = 1;
  cond.first_seed = first_seed;
  SequenceOptions o;
  o.sampler.kind = SamplerKind::Ddim;
  o.sampler.steps = steps;
  o.crossfade = fade;
  Generator g(seed);
  return sample_sequence(model, cosine_schedule(1000), cond, frames, o, g);
}

}  // namespace

TEST_CASE("sequence sampler: no jump at clip borders beyond the motion's own frame-to-frame change",
          "[sampler][stitch]") {
  const Denoiser& model = trained().model;
  const int64_t frames = 320;  // 4 clips
  const Tensor x = sample_frames(model, frames, Crossfade::Linear, 11);  // (frames, D)
  REQUIRE(x.dim(0) == frames);
  // Output row 80k − 8 is where clip k's blended frames start (SPEC §4); the joins span
  // rows 80k − 9 … 80k.
  std::vector<bool> border(frames - 1, false);
  for (int64_t k = 1; k < 4; ++k)
    for (int64_t r = 80 * k - 9; r <= 80 * k; ++r) border[r] = true;
  double worst_border = 0, worst_inside = 0, mean_inside = 0;
  int64_t n_inside = 0;
  std::vector<double> inside;
  for (int64_t r = 0; r + 1 < frames; ++r) {
    const double d = delta(x, r);
    if (border[r]) {
      worst_border = std::max(worst_border, d);
    } else {
      worst_inside = std::max(worst_inside, d);
      inside.push_back(d);
      mean_inside += d;
      ++n_inside;
    }
  }
  mean_inside /= n_inside;
  // "The motion's own frame-to-frame change": the 95th percentile of the steps inside clips
  // (the largest one can be an outlier of a briefly trained model).
  std::sort(inside.begin(), inside.end());
  const double p95 = inside[static_cast<size_t>(0.95 * (inside.size() - 1))];
  INFO("largest step at a border " << worst_border << "; inside clips: 95th percentile " << p95 << ", largest "
                                   << worst_inside << ", mean " << mean_inside);
  CHECK(worst_border <= p95);
  // The model learned smooth motion: a typical step is small next to the motion's range.
  double lo = 1e9, hi = -1e9;
  for (int64_t r = 0; r < frames; ++r) lo = std::min<double>(lo, x[r * x.dim(1) + 3]), hi = std::max<double>(hi, x[r * x.dim(1) + 3]);
  CHECK(mean_inside < 0.25 * (hi - lo) * std::sqrt(double(x.dim(1))));
}

TEST_CASE("sequence sampler: any length, also shorter than one clip, and deterministic", "[sampler][stitch]") {
  Generator init(8);
  Denoiser model(small_config(), init);  // lengths and determinism need no training
  model.eval();
  for (int64_t frames : {1, 7, 60, 80, 81, 170}) {
    INFO("frames = " << frames);
    const Tensor a = sample_frames(model, frames, Crossfade::Dsg, 3);
    CHECK(a.dim(0) == frames);
    CHECK(a.dim(1) == model.config().motion_dim);
    const Tensor b = sample_frames(model, frames, Crossfade::Dsg, 3);
    CHECK(a.to_vector() == b.to_vector());
  }
}

TEST_CASE("sequence sampler: a given first seed conditions clip 0, zeros are the reference", "[sampler][stitch]") {
  Generator init(9), g(10);
  Denoiser model(small_config(), init);
  model.eval();
  const DenoiserConfig& c = model.config();
  const int64_t frames = 120;  // 2 clips
  const auto sample = [&](const Tensor& first_seed) {
    return sample_frames(model, frames, Crossfade::Linear, 7, 5, first_seed).to_vector();
  };
  const std::vector<real> reference = sample(Tensor());
  CHECK(sample(Tensor::zeros(Shape{c.n_seed, c.motion_dim})) == reference);  // zeros = no first seed
  const std::vector<real> seeded = sample(dgtest::random_normal(Shape{c.n_seed, c.motion_dim}, g));
  double moved = 0;
  for (size_t i = 0; i < seeded.size(); ++i) moved = std::max(moved, std::fabs(double(seeded[i]) - reference[i]));
  CHECK(moved > 1e-3);
  CHECK_THROWS_WITH(sample(Tensor::zeros(Shape{c.n_seed + 1, c.motion_dim})), Catch::Contains("first clip's seed"));
}
