// The reverse-process loop (diffusion/sampler) against an analytic x0-predictor, and the
// guidance / interpolation algebra of GuidedDenoiser on a tiny denoiser.
#include <catch2/catch.hpp>

#include "common/tensor_compare.hpp"
#include <cmath>

#include "diffusion/guided_denoiser.hpp"
#include "diffusion/sampler.hpp"
#include "common/test_configs.hpp"

using namespace dg;
using dgtest::max_abs_diff;

namespace {

// Data x0 ~ N(mu, s²) element-wise. The exact posterior mean E[x0 | x_t] is the optimal
// x0-predictor, so a correct sampler must return samples of N(mu, s²).
struct GaussianData {
  double mu = 0.7, s = 0.5;
  NoiseSchedule base = cosine_schedule(1000);
  X0Predictor predictor() const {
    return [this](const Tensor& x_t, int64_t t) {
      const double ab = base.alphas_cumprod[static_cast<size_t>(t)];
      const double k = std::sqrt(ab) * s * s / (ab * s * s + 1 - ab), c = (1 - ab) * mu / (ab * s * s + 1 - ab);
      Tensor out = Tensor::empty(x_t.shape());
      for (int64_t i = 0; i < x_t.numel(); ++i) out[i] = static_cast<real>(k * x_t[i] + c);
      return out;
    };
  }
};

struct Moments {
  double mean = 0, std = 0;
};
Moments moments(const Tensor& x) {
  double s = 0, ss = 0;
  for (int64_t i = 0; i < x.numel(); ++i) s += x[i];
  const double m = s / x.numel();
  for (int64_t i = 0; i < x.numel(); ++i) ss += (x[i] - m) * (x[i] - m);
  return {m, std::sqrt(ss / x.numel())};
}

Tensor run(const GaussianData& d, SamplerKind kind, int64_t steps, double eta, uint64_t seed, int64_t n = 20000) {
  SamplerOptions o;
  o.kind = kind;
  o.steps = steps;
  o.eta = eta;
  Generator g(seed);
  return sample_loop(sampling_schedule(d.base, o), o, d.predictor(), Shape{4, n / 4}, g);
}


ClipCondition random_condition(const DenoiserConfig& c, Generator& g) {
  ClipCondition cc;
  cc.style = Tensor::zeros(Shape{c.style_dim()});
  cc.style[1] = 1;
  cc.seed = dgtest::random_normal(Shape{c.n_seed, c.motion_dim}, g);
  cc.audio = dgtest::random_normal(Shape{c.n_poses, c.audio_dim}, g);
  return cc;
}


// One plain forward with explicit keep-masks (the reference the two-pass rows are compared with).
Tensor single_pass(const Denoiser& model, const ClipCondition& c, const Tensor& x_t, int64_t t, bool keep,
                   bool keep_seed_anyway = false) {
  const DenoiserConfig& cfg = model.config();
  DenoiserInput in;
  in.x_t = x_t.reshape(Shape{1, cfg.n_poses, cfg.motion_dim});
  in.t = {t};
  in.style = c.style.reshape(Shape{1, cfg.style_dim()});
  in.seed = c.seed.reshape(Shape{1, cfg.n_seed, cfg.motion_dim});
  in.audio = c.audio.reshape(Shape{1, cfg.n_poses, cfg.audio_dim});
  in.style_keep = Tensor::full(Shape{1}, keep ? 1 : 0);
  in.seed_keep = Tensor::full(Shape{1}, keep || keep_seed_anyway ? 1 : 0);
  NoGradGuard ng;
  Generator unused;
  return model.forward(in, unused).value();
}

}  // namespace

TEST_CASE("sampler: schedules for every sampler and step count", "[sampler]") {
  const NoiseSchedule base = cosine_schedule(1000);
  SamplerOptions o;
  CHECK(sampling_schedule(base, o).betas == base.betas);  // 1000 steps = the reference schedule
  o.kind = SamplerKind::Ddim;
  o.steps = 50;
  const NoiseSchedule d = sampling_schedule(base, o);
  REQUIRE(d.steps() == 50);
  CHECK(d.timestep_map[0] == 0);
  CHECK(d.timestep_map[1] == 20);  // improved-diffusion's "ddim50": stride 20
  CHECK(d.timestep_map[49] == 980);
  // ᾱ at the kept steps is that of the base process.
  CHECK(d.alphas_cumprod[10] == Approx(base.alphas_cumprod[200]).epsilon(1e-12));
  o.kind = SamplerKind::Ddpm;
  const NoiseSchedule p = sampling_schedule(base, o);
  CHECK(p.timestep_map.front() == 0);
  CHECK(p.timestep_map.back() == 999);  // evenly strided over 0…999 inclusive
  o.kind = SamplerKind::Ddim;
  o.steps = 300;  // no integer stride gives 300 of 1000: falls back to the even respacing
  CHECK(sampling_schedule(base, o).steps() == 300);
  o.steps = 0;
  CHECK_THROWS_WITH(sampling_schedule(base, o), Catch::Contains("steps must be in [1, 1000]"));
  o.steps = 1001;
  CHECK_THROWS(sampling_schedule(base, o));
  CHECK_THROWS_WITH(parse_sampler_kind("plms"), Catch::Contains("unknown sampler 'plms'"));
}

TEST_CASE("sampler: ancestral DDPM over 1000 steps reaches the data distribution", "[sampler]") {
  GaussianData d;
  const Moments m = moments(run(d, SamplerKind::Ddpm, 1000, 0, 1));
  CHECK(m.mean == Approx(d.mu).margin(0.02));
  CHECK(m.std == Approx(d.s).margin(0.02));
}

TEST_CASE("sampler: DDIM with all 1000 steps and eta 1 equals ancestral DDPM", "[sampler]") {
  GaussianData d;
  const Tensor ddpm = run(d, SamplerKind::Ddpm, 1000, 0, 3);
  const Tensor ddim = run(d, SamplerKind::Ddim, 1000, 1.0, 4);  // independent noise
  const Moments a = moments(ddpm), b = moments(ddim);
  CHECK(b.mean == Approx(d.mu).margin(0.02));
  CHECK(b.std == Approx(d.s).margin(0.02));
  CHECK(b.mean == Approx(a.mean).margin(0.02));
  CHECK(b.std == Approx(a.std).margin(0.02));
  // With η = 1 DDIM's σ_t is the posterior standard deviation and its mean the posterior mean,
  // so from the same noise both samplers follow the same path up to rounding.
  const Tensor same_noise = run(d, SamplerKind::Ddim, 1000, 1.0, 3);
  CHECK(max_abs_diff(same_noise, ddpm) < 1e-3);
  // η = 0 is a different (deterministic) map: far from the ancestral path.
  CHECK(max_abs_diff(run(d, SamplerKind::Ddim, 1000, 0.0, 3), ddpm) > 0.1);
}

TEST_CASE("sampler: DDIM eta 0 is deterministic given x_T and draws only x_T", "[sampler]") {
  GaussianData d;
  SamplerOptions o;
  o.kind = SamplerKind::Ddim;
  o.steps = 50;
  const NoiseSchedule s = sampling_schedule(d.base, o);
  Generator g1(9), g2(9);
  const Tensor a = sample_loop(s, o, d.predictor(), Shape{2, 500}, g1);
  const Tensor b = sample_loop(s, o, d.predictor(), Shape{2, 500}, g2);
  CHECK(max_abs_diff(a, b) == 0);
  Generator only_x_T(9);
  Tensor x_T = Tensor::empty(Shape{2, 500});
  only_x_T.normal(x_T.data(), x_T.numel());
  CHECK(g1.offset() == only_x_T.offset());  // nothing drawn after x_T
  // 50 deterministic steps still land on the data distribution.
  const Moments m = moments(run(d, SamplerKind::Ddim, 50, 0, 5));
  CHECK(m.mean == Approx(d.mu).margin(0.02));
  CHECK(m.std == Approx(d.s).margin(0.03));
}

TEST_CASE("sampler: respaced DDPM with 50 steps reaches the data distribution", "[sampler]") {
  GaussianData d;
  const Moments m = moments(run(d, SamplerKind::Ddpm, 50, 0, 6));
  CHECK(m.mean == Approx(d.mu).margin(0.02));
  // Fixed-small variance leaves out c1²·Var(x0 | x_t), which is no longer negligible when each
  // step spans 20 of the original ones: the spread comes out a little narrow (0.47 for 0.5),
  // never wider.
  CHECK(m.std == Approx(d.s).margin(0.05));
  CHECK(m.std <= d.s + 0.01);
  // Progress is reported once per step.
  SamplerOptions o;
  o.steps = 50;
  int64_t calls = 0, last = 0;
  Generator g(1);
  sample_loop(sampling_schedule(d.base, o), o, d.predictor(), Shape{1, 8}, g, [&](int64_t done, int64_t total) {
    ++calls;
    last = done;
    CHECK(total == 50);
  });
  CHECK(calls == 50);
  CHECK(last == 50);
}

TEST_CASE("sampler: guidance with gamma 1 equals the plain conditional pass", "[sampler][guidance]") {
  Generator init(11), g(12);
  Denoiser model(dgtest::trainable_config(), init);
  model.eval();
  const DenoiserConfig& c = model.config();
  const ClipCondition cond = random_condition(c, g);
  const Tensor x = dgtest::random_normal(Shape{1, c.n_poses, c.motion_dim}, g);
  GuidedDenoiser plain(model, cond, {});
  REQUIRE(plain.batch() == 1);
  const Tensor a = plain(x, 417);
  CHECK(max_abs_diff(a, single_pass(model, cond, x, 417, true)) < 1e-6);

  GuidanceOptions go;
  go.mode = TwoPass::Guidance;
  go.gamma = 1.0;
  GuidedDenoiser two(model, cond, go);
  REQUIRE(two.batch() == 2);  // both conditions in one batch of 2
  CHECK(max_abs_diff(two(x, 417), a) < 1e-5);

  // γ = 0 is the masked condition alone, γ = 2.5 extrapolates: γ·G(c) + (1 − γ)·G(c∅).
  const Tensor uncond = single_pass(model, cond, x, 417, false);
  REQUIRE(max_abs_diff(uncond, a) > 1e-3);  // dropping style and seed changes the output
  go.gamma = 0.0;
  CHECK(max_abs_diff(GuidedDenoiser(model, cond, go)(x, 417), uncond) < 1e-5);
  go.gamma = 2.5;
  const Tensor extra = GuidedDenoiser(model, cond, go)(x, 417);
  double worst = 0;
  for (int64_t i = 0; i < a.numel(); ++i) worst = std::max(worst, std::fabs(extra[i] - (2.5 * a[i] - 1.5 * uncond[i])));
  CHECK(worst < 1e-4);
}

TEST_CASE("sampler: style guidance drops the style alone and keeps the seed", "[sampler][guidance]") {
  Generator init(31), g(32);
  Denoiser model(dgtest::trainable_config(), init);
  model.eval();
  const ClipCondition cond = random_condition(model.config(), g);
  const DenoiserConfig& c = model.config();
  const Tensor x = dgtest::random_normal(Shape{1, c.n_poses, c.motion_dim}, g);
  const Tensor a = single_pass(model, cond, x, 300, true);
  const Tensor style_dropped = single_pass(model, cond, x, 300, false, /*keep_seed_anyway=*/true);
  const Tensor both_dropped = single_pass(model, cond, x, 300, false);
  REQUIRE(max_abs_diff(style_dropped, both_dropped) > 1e-3);  // the seed matters to this model
  GuidanceOptions go;
  go.mode = TwoPass::Guidance;
  go.keep_seed = true;
  go.gamma = 0.0;
  CHECK(max_abs_diff(GuidedDenoiser(model, cond, go)(x, 300), style_dropped) < 1e-5);
  go.gamma = 3.0;
  const Tensor extra = GuidedDenoiser(model, cond, go)(x, 300);
  double worst = 0;
  for (int64_t i = 0; i < a.numel(); ++i) worst = std::max(worst, std::fabs(double(extra[i]) - (3.0 * a[i] - 2.0 * style_dropped[i])));
  CHECK(worst < 1e-4);
}

TEST_CASE("sampler: guidance against silence keeps style and seed and plays silence in every frame", "[sampler][guidance]") {
  Generator init(41), g(42);
  Denoiser model(dgtest::trainable_config(), init);
  model.eval();
  const DenoiserConfig& c = model.config();
  const ClipCondition cond = random_condition(c, g);
  const Tensor x = dgtest::random_normal(Shape{1, c.n_poses, c.motion_dim}, g);
  const Tensor silence = dgtest::random_normal(Shape{c.audio_dim}, g);  // any one frame's feature
  ClipCondition silent = cond;  // the same condition hearing `silence` in every frame
  silent.audio = Tensor::empty(Shape{c.n_poses, c.audio_dim});
  for (int64_t m = 0; m < c.n_poses; ++m)
    for (int64_t a = 0; a < c.audio_dim; ++a) silent.audio[m * c.audio_dim + a] = silence[a];
  const Tensor speech = single_pass(model, cond, x, 300, true);
  const Tensor quiet = single_pass(model, silent, x, 300, true);
  REQUIRE(max_abs_diff(speech, quiet) > 1e-3);  // the speech matters to this model
  GuidanceOptions go;
  go.mode = TwoPass::Guidance;
  go.silence = silence;
  go.gamma = 0.0;  // the second row alone: style and seed kept, the speech replaced
  CHECK(max_abs_diff(GuidedDenoiser(model, cond, go)(x, 300), quiet) < 1e-5);
  go.gamma = 1.5;
  const Tensor guided = GuidedDenoiser(model, cond, go)(x, 300);
  double worst = 0;
  for (int64_t i = 0; i < speech.numel(); ++i)
    worst = std::max(worst, std::fabs(double(guided[i]) - (1.5 * speech[i] - 0.5 * quiet[i])));
  CHECK(worst < 1e-4);
  // Speech that is silence throughout gains nothing from the guidance.
  CHECK(max_abs_diff(GuidedDenoiser(model, silent, go)(x, 300), quiet) < 1e-5);
  go.silence = Tensor::zeros(Shape{c.audio_dim + 1});
  CHECK_THROWS_WITH(GuidedDenoiser(model, cond, go), Catch::Contains("silent speech feature has"));
}

TEST_CASE("sampler: emotion interpolation is gamma·G(e1) + (1 − gamma)·G(e2)", "[sampler][guidance]") {
  Generator init(21), g(22);
  Denoiser model(dgtest::trainable_config(), init);
  model.eval();
  const DenoiserConfig& c = model.config();
  ClipCondition e1 = random_condition(c, g);
  ClipCondition e2 = e1;
  e2.style = Tensor::zeros(Shape{c.style_dim()});
  e2.style[2] = 2.0;  // a scaled one-hot (the intensity flag)
  const Tensor x = dgtest::random_normal(Shape{1, c.n_poses, c.motion_dim}, g);
  const Tensor a = single_pass(model, e1, x, 90, true), b = single_pass(model, e2, x, 90, true);
  REQUIRE(max_abs_diff(a, b) > 1e-3);
  GuidanceOptions go;
  go.mode = TwoPass::Interpolation;
  go.style2 = e2.style;
  go.gamma = 1.0;
  CHECK(max_abs_diff(GuidedDenoiser(model, e1, go)(x, 90), a) < 1e-5);
  go.gamma = 0.0;
  CHECK(max_abs_diff(GuidedDenoiser(model, e1, go)(x, 90), b) < 1e-5);
  go.gamma = 0.25;
  const Tensor mix = GuidedDenoiser(model, e1, go)(x, 90);
  double worst = 0;
  for (int64_t i = 0; i < a.numel(); ++i) worst = std::max(worst, std::fabs(mix[i] - (0.25 * a[i] + 0.75 * b[i])));
  CHECK(worst < 1e-5);
  // A missing second emotion is an error, not a silent single pass.
  go.style2 = Tensor();
  CHECK_THROWS_WITH(GuidedDenoiser(model, e1, go), Catch::Contains("second style"));
}

TEST_CASE("sampler: the denoiser must be in eval mode", "[sampler]") {
  Generator init(1), g(2);
  Denoiser model(dgtest::trainable_config(), init);
  const ClipCondition cond = random_condition(model.config(), g);
  CHECK_THROWS_WITH(GuidedDenoiser(model, cond, {}), Catch::Contains("eval mode"));
}
