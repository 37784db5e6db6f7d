// The diffusion step math: forward noising, posterior, DDPM / DDIM steps, guidance, the loss.
#include <catch2/catch.hpp>

#include "common/random_tensor.hpp"
#include "common/tensor_compare.hpp"
#include <cmath>

#include "autograd/ops.hpp"
#include "diffusion/gaussian.hpp"

using namespace dg;
using dgtest::max_abs_diff;
using dgtest::random_normal;

TEST_CASE("sample_timesteps is uniform over the steps", "[diffusion]") {
  Generator g(7);
  const auto t = sample_timesteps(100000, 10, g);
  std::vector<int> hist(10, 0);
  for (int64_t ti : t) {
    REQUIRE(ti >= 0);
    REQUIRE(ti < 10);
    ++hist[static_cast<size_t>(ti)];
  }
  for (int h : hist) CHECK(std::abs(h - 10000) < 400);  // 4 standard deviations
  Generator a(3), b(3);
  CHECK(sample_timesteps(50, 1000, a) == sample_timesteps(50, 1000, b));
}

TEST_CASE("q_sample mixes x0 and noise per row", "[diffusion]") {
  const NoiseSchedule s = cosine_schedule(1000);
  const Tensor x0 = random_normal({3, 4, 5}, 1), noise = random_normal({3, 4, 5}, 2);
  const std::vector<int64_t> t{0, 499, 999};
  const Tensor xt = q_sample(s, x0, t, noise);
  for (int64_t b = 0; b < 3; ++b)
    for (int64_t i = 0; i < 20; ++i) {
      const size_t tb = static_cast<size_t>(t[static_cast<size_t>(b)]);
      const double expect = s.sqrt_alphas_cumprod[tb] * x0[b * 20 + i] + s.sqrt_one_minus_alphas_cumprod[tb] * noise[b * 20 + i];
      CHECK(xt[b * 20 + i] == Approx(expect).margin(1e-5));
    }
  CHECK_THROWS_WITH(q_sample(s, x0, {0, 1}, noise), Catch::Contains("2 timesteps"));
  CHECK_THROWS_WITH(q_sample(s, x0, {0, 1, 1000}, noise), Catch::Contains("timestep 1000"));
}

TEST_CASE("DDPM step: posterior mean plus sigma noise, no noise at t = 0", "[diffusion]") {
  const NoiseSchedule s = cosine_schedule(1000);
  const Tensor x0 = random_normal({2, 3, 4}, 3), xt = random_normal({2, 3, 4}, 4), z = random_normal({2, 3, 4}, 5);
  const std::vector<int64_t> t{0, 500};
  const Tensor mean = posterior_mean(s, x0, xt, t);
  const Tensor next = ddpm_step(s, x0, xt, t, z);
  for (int64_t i = 0; i < 12; ++i) {
    CHECK(mean[i] == Approx(double(x0[i])).margin(1e-6));  // c1 = 1, c2 = 0 at t = 0
    CHECK(next[i] == mean[i]);
    const double sigma = std::sqrt(s.posterior_variance[500]);
    CHECK(next[12 + i] == Approx(mean[12 + i] + sigma * z[12 + i]).margin(1e-5));
  }
  CHECK(posterior_variance(s, 500) == s.posterior_variance[500]);
  CHECK(posterior_log_variance(s, 0) == s.posterior_log_variance_clipped[1]);
}

TEST_CASE("DDIM with eta = 0 moves an exact x0 along its own noise", "[diffusion]") {
  // With x̂0 = x0 and x_t = q_sample(x0, t, ε), a deterministic DDIM step lands on
  // q_sample(x0, t−1, ε): the same noise, one step less of it.
  const NoiseSchedule s = respace(cosine_schedule(1000), space_timesteps(1000, 50));
  const Tensor x0 = random_normal({2, 6}, 6), eps = random_normal({2, 6}, 7);
  const std::vector<int64_t> t{30, 1}, tm1{29, 0};
  const Tensor xt = q_sample(s, x0, t, eps);
  const Tensor recovered = eps_from_x0(s, xt, t, x0);
  CHECK(max_abs_diff(recovered, eps) < 1e-4);
  const Tensor next = ddim_step(s, x0, xt, t, 0.0, Tensor());
  CHECK(max_abs_diff(next, q_sample(s, x0, tm1, eps)) < 1e-4);
  // Deterministic: the same inputs give the same bits.
  CHECK(max_abs_diff(next, ddim_step(s, x0, xt, t, 0.0, Tensor())) == 0.0);
}

TEST_CASE("DDIM with eta = 1 on the full schedule is the DDPM posterior", "[diffusion]") {
  const NoiseSchedule s = cosine_schedule(1000);
  const Tensor x0 = random_normal({4, 8}, 8), xt = random_normal({4, 8}, 9), z = random_normal({4, 8}, 10);
  const std::vector<int64_t> t{1, 200, 700, 998};
  // Mean (noise 0) equals the posterior mean; the noise scale equals the posterior σ.
  const Tensor zero = Tensor::zeros({4, 8});
  const Tensor ddim_mean = ddim_step(s, x0, xt, t, 1.0, zero);
  CHECK(max_abs_diff(ddim_mean, posterior_mean(s, x0, xt, t)) < 1e-4);
  const Tensor ddim = ddim_step(s, x0, xt, t, 1.0, z), ddpm = ddpm_step(s, x0, xt, t, z);
  CHECK(max_abs_diff(ddim, ddpm) < 1e-4);
}

TEST_CASE("guidance combines two predictions", "[diffusion]") {
  const Tensor a = random_normal({2, 5}, 11), b = random_normal({2, 5}, 12);
  CHECK(max_abs_diff(guide(a, b, 1.0), a) == 0.0);
  CHECK(max_abs_diff(guide(a, b, 0.0), b) == 0.0);
  const Tensor g2 = guide(a, b, 2.0);
  for (int64_t i = 0; i < 10; ++i) CHECK(g2[i] == Approx(2.0 * a[i] - b[i]).margin(1e-6));
}

TEST_CASE("x0 loss is smooth L1 with delta 1, mean over all elements", "[diffusion]") {
  Var pred = Var::parameter(Tensor::from({2, 2}, {0.5f, 2.0f, -3.0f, 0.0f}));
  const Tensor target = Tensor::zeros({2, 2});
  Var loss = x0_loss(pred, target);
  // 0.5·0.5² = 0.125; |2| − 0.5 = 1.5; |−3| − 0.5 = 2.5; 0.
  CHECK(loss.item() == Approx((0.125 + 1.5 + 2.5 + 0.0) / 4).epsilon(1e-6));
  loss.backward();
  CHECK(pred.grad()[0] == Approx(0.5 / 4));
  CHECK(pred.grad()[1] == Approx(1.0 / 4));
  CHECK(pred.grad()[2] == Approx(-1.0 / 4));
}

TEST_CASE("velocity loss is smooth L1 between frame differences, mean over B·(M−1)·D", "[diffusion]") {
  // (B=1, M=3, D=2): predicted differences (1, -1), (2.5, 1); target differences (0, 0), (0.5, 3).
  Var pred = Var::parameter(Tensor::from({1, 3, 2}, {0.0f, 1.0f, 1.0f, 0.0f, 3.5f, 1.0f}));
  const Tensor target = Tensor::from({1, 3, 2}, {0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 3.0f});
  Var loss = velocity_loss(pred, target);
  // errors 1, −1, 2, −2: 0.5, 0.5, 1.5, 1.5.
  CHECK(loss.item() == Approx((0.5 + 0.5 + 1.5 + 1.5) / 4).epsilon(1e-6));
  loss.backward();
  // d/d pred[m] = g(m−1) − g(m) with g the smooth-L1 slope of difference m, over 4 elements.
  const float g[2][2] = {{1.0f, -1.0f}, {1.0f, -1.0f}};  // (differences, D): slopes of 1, −1, 2, −2
  for (int d = 0; d < 2; ++d) {
    CHECK(pred.grad()[0 * 2 + d] == Approx(-g[0][d] / 4));
    CHECK(pred.grad()[1 * 2 + d] == Approx((g[0][d] - g[1][d]) / 4));
    CHECK(pred.grad()[2 * 2 + d] == Approx(g[1][d] / 4));
  }
  // A constant offset costs nothing: only the frame-to-frame changes count.
  Var shifted = Var::parameter(Tensor::from({1, 3, 2}, {5.0f, 5.0f, 5.0f, 5.0f, 5.0f, 5.0f}));
  CHECK(velocity_loss(shifted, Tensor::zeros({1, 3, 2})).item() == 0.0);
  CHECK_THROWS_WITH(velocity_loss(Var::parameter(Tensor::zeros({1, 1, 2})), Tensor::zeros({1, 1, 2})),
                    Catch::Contains("M >= 2"));
}
