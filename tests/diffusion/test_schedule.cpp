// The cosine schedule and its respacing against values computed with NumPy from SPEC §2.
#include <catch2/catch.hpp>
#include <cmath>

#include "diffusion/schedule.hpp"

using namespace dg;

TEST_CASE("cosine schedule reproduces the reference betas and alpha-bar", "[diffusion]") {
  const NoiseSchedule s = cosine_schedule(1000);
  REQUIRE(s.steps() == 1000);
  CHECK(s.betas[0] == Approx(4.128422482196914e-05).epsilon(1e-12));
  CHECK(s.alphas_cumprod[499] == Approx(0.4938435904406382).epsilon(1e-12));
  CHECK(s.betas[999] == 0.999);
  CHECK(s.betas[998] == Approx(0.7499993929011166).epsilon(1e-12));
  int clipped = 0;
  for (double b : s.betas) clipped += b >= 0.999;
  CHECK(clipped == 1);
  for (int64_t i = 0; i < 1000; ++i) CHECK(s.timestep_map[static_cast<size_t>(i)] == i);
}

TEST_CASE("posterior coefficients and the clipped log variance", "[diffusion]") {
  const NoiseSchedule s = cosine_schedule(1000);
  CHECK(s.posterior_mean_coef1[0] == Approx(1.0).epsilon(1e-12));
  CHECK(s.posterior_mean_coef2[0] == Approx(0.0).margin(1e-15));
  CHECK(s.posterior_variance[0] == 0.0);
  CHECK(s.posterior_mean_coef1[1] == Approx(0.5277814093344871).epsilon(1e-10));
  CHECK(s.posterior_mean_coef2[1] == Approx(0.47221859042675934).epsilon(1e-10));
  CHECK(s.posterior_variance[1] == Approx(2.178949614569182e-05).epsilon(1e-10));
  CHECK(s.posterior_mean_coef1[500] == Approx(0.004367866899526329).epsilon(1e-10));
  CHECK(s.posterior_mean_coef2[500] == Approx(0.9953562794552251).epsilon(1e-10));
  CHECK(s.posterior_variance[500] == Approx(0.0031460051254634824).epsilon(1e-10));
  CHECK(s.posterior_mean_coef1[999] == Approx(0.0015568917154901703).epsilon(1e-10));
  CHECK(s.posterior_mean_coef2[999] == Approx(0.03162269987413465).epsilon(1e-10));
  CHECK(s.posterior_variance[999] == Approx(0.9989975760881921).epsilon(1e-10));
  // log σ²_0 is clipped to the t = 1 value.
  CHECK(s.posterior_log_variance_clipped[0] == s.posterior_log_variance_clipped[1]);
  CHECK(s.posterior_log_variance_clipped[1] == Approx(-10.734082532465003).epsilon(1e-10));
  CHECK(s.posterior_log_variance_clipped[999] == Approx(-0.0010029266746731796).epsilon(1e-8));
}

TEST_CASE("space_timesteps and ddim_timesteps pick improved-diffusion's steps", "[diffusion]") {
  const auto k50 = space_timesteps(1000, 50);
  REQUIRE(k50.size() == 50);
  CHECK(std::vector<int64_t>(k50.begin(), k50.begin() + 5) == std::vector<int64_t>{0, 20, 41, 61, 82});
  CHECK(k50.back() == 999);
  CHECK(space_timesteps(1000, 7) == std::vector<int64_t>{0, 166, 333, 500, 666, 832, 999});
  CHECK(space_timesteps(10, 4) == std::vector<int64_t>{0, 3, 6, 9});
  CHECK(space_timesteps(1000, 1) == std::vector<int64_t>{0});
  const auto d50 = ddim_timesteps(1000, 50);
  REQUIRE(d50.size() == 50);
  CHECK(d50[1] == 20);
  CHECK(d50.back() == 980);
  CHECK_THROWS_WITH(ddim_timesteps(1000, 300), Catch::Contains("no integer stride"));
  CHECK_THROWS_WITH(space_timesteps(1000, 1001), Catch::Contains("cannot keep 1001 of 1000"));
}

TEST_CASE("respacing keeps alpha-bar at the kept steps and recomputes beta", "[diffusion]") {
  const NoiseSchedule base = cosine_schedule(1000);
  SECTION("all steps: the same schedule") {
    std::vector<int64_t> all(1000);
    for (int64_t i = 0; i < 1000; ++i) all[static_cast<size_t>(i)] = i;
    const NoiseSchedule s = respace(base, all);
    for (size_t i = 0; i < 1000; ++i) {
      CHECK(s.betas[i] == Approx(base.betas[i]).epsilon(1e-9));
      CHECK(s.posterior_variance[i] == Approx(base.posterior_variance[i]).epsilon(1e-8).margin(1e-15));
    }
  }
  SECTION("50 steps") {
    const auto keep = space_timesteps(1000, 50);
    const NoiseSchedule s = respace(base, keep);
    REQUIRE(s.steps() == 50);
    CHECK(s.timestep_map == keep);
    CHECK(s.betas[0] == Approx(4.128422482196914e-05).epsilon(1e-10));
    CHECK(s.betas[1] == Approx(0.0018445632572497983).epsilon(1e-10));
    CHECK(s.betas[49] == Approx(0.9999974991924032).epsilon(1e-10));
    for (size_t j = 0; j < keep.size(); ++j)
      CHECK(s.alphas_cumprod[j] == Approx(base.alphas_cumprod[static_cast<size_t>(keep[j])]).epsilon(1e-9));
  }
  SECTION("respacing a respaced schedule maps to the original timesteps") {
    const NoiseSchedule s = respace(respace(base, space_timesteps(1000, 100)), {0, 50, 99});
    CHECK(s.timestep_map == std::vector<int64_t>{0, 505, 999});
  }
  CHECK_THROWS_WITH(respace(base, {5, 5}), Catch::Contains("must increase"));
  CHECK_THROWS_WITH(respace(base, {1000}), Catch::Contains("must increase"));
}
