// Checkpoints: round trip with training state and extra groups, corrupted and mismatched files.
#include <filesystem>
#include <fstream>

#include "common/python_reference.hpp"
#include "common/test_configs.hpp"
#include "nn/denoiser.hpp"
#include "nn/checkpoint.hpp"
#include "nn/config_json.hpp"

using namespace dg;
using dgtest::random_input;
using dgtest::random_normal;

TEST_CASE("checkpoint round trip: weights, config, AdamW state, RNG state and extra groups") {
  const std::string dir = dgtest::fresh_scratch_dir("checkpoint_roundtrip");
  const DenoiserConfig c = dgtest::gradcheck_config(5);
  Generator init(3);
  Denoiser model(c, init);
  AdamW opt(model.named_parameters(), AdamWOptions{2e-4, 0.8, 0.99, 1e-7, 0.05});
  for (auto& [n, p] : model.named_parameters()) p.grad() = random_normal(p.shape(), 5);
  opt.step();
  opt.step();
  Generator rng(42);
  rng.uniform(Tensor::empty(Shape{17}).data(), 17);
  save_checkpoint(dir + "/ck.h5", model, &opt, &rng, [](H5File& f) { f.write("/stats/mean", Tensor::full(Shape{3}, 2)); });
  REQUIRE(!std::filesystem::exists(dir + "/ck.h5.tmp"));

  std::unique_ptr<Denoiser> back = load_denoiser(dir + "/ck.h5");
  CHECK(config_to_json(back->config()) == config_to_json(c));
  auto a = model.named_parameters(), b = back->named_parameters();
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].first == b[i].first);
    for (int64_t k = 0; k < a[i].second.numel(); ++k) REQUIRE(a[i].second.value()[k] == b[i].second.value()[k]);
  }
  H5File f(dir + "/ck.h5", H5File::Mode::Read);
  CHECK(f.attr_string("/", "format") == "deepgesture-checkpoint");
  CHECK(f.attr_int("/", "version") == 1);
  CHECK(f.read("/stats/mean")[2] == 2);
  AdamW opt2(back->named_parameters(), AdamWOptions{});
  load_optimizer_state(f, opt2);
  CHECK(opt2.step_count() == 2);
  CHECK(opt2.options().lr == 2e-4);
  CHECK(opt2.options().beta1 == 0.8);
  CHECK(opt2.options().weight_decay == 0.05);
  for (size_t i = 0; i < opt.slots().size(); ++i)
    for (int64_t k = 0; k < opt.slots()[i].exp_avg.numel(); ++k) {
      REQUIRE(opt.slots()[i].exp_avg[k] == opt2.slots()[i].exp_avg[k]);
      REQUIRE(opt.slots()[i].exp_avg_sq[k] == opt2.slots()[i].exp_avg_sq[k]);
    }
  Generator rng2(0);
  REQUIRE(has_rng_state(f));
  load_rng_state(f, rng2);
  CHECK(rng2.seed() == 42);
  CHECK(rng2.offset() == 17);
  CHECK(rng2.next_uniform() == rng.next_uniform());
}

TEST_CASE("a truncated checkpoint is an error, and saving never leaves a torn file") {
  const std::string dir = dgtest::fresh_scratch_dir("checkpoint_truncated");
  Generator init(3);
  Denoiser model(dgtest::gradcheck_config(0), init);
  save_checkpoint(dir + "/ck.h5", model);
  const auto size = std::filesystem::file_size(dir + "/ck.h5");
  std::filesystem::copy_file(dir + "/ck.h5", dir + "/cut.h5");
  std::filesystem::resize_file(dir + "/cut.h5", size / 2);
  CHECK_THROWS_AS(load_denoiser(dir + "/cut.h5"), Error);
  {
    std::ofstream junk(dir + "/junk.h5");
    junk << "not hdf5";
  }
  CHECK_THROWS_AS(load_denoiser(dir + "/junk.h5"), Error);
  // A failing extra writer leaves the previous checkpoint intact.
  CHECK_THROWS(save_checkpoint(dir + "/ck.h5", model, nullptr, nullptr, [](H5File&) { DG_FAIL("disk full"); }));
  CHECK(std::filesystem::file_size(dir + "/ck.h5") == size);
  CHECK_NOTHROW(load_denoiser(dir + "/ck.h5"));
}

TEST_CASE("a mismatched checkpoint reports every missing, unexpected and mis-shaped name at once") {
  const std::string dir = dgtest::fresh_scratch_dir("checkpoint_mismatch");
  const DenoiserConfig c = dgtest::gradcheck_config(0);
  Generator init(3);
  Denoiser model(c, init);
  // Write a file by hand: one parameter missing, one mis-shaped, one extra.
  {
    H5File f(dir + "/bad.h5", H5File::Mode::Create);
    f.set_attr("/", "format", std::string("deepgesture-checkpoint"));
    f.set_attr("/", "version", int64_t{1});
    f.set_attr("/", "config", config_to_json(c));
    for (auto& [n, p] : model.named_parameters()) {
      if (n == "embed_style.bias") continue;
      if (n == "input_process2.weight") f.write("/model/" + n, Tensor::zeros(Shape{3, 3}));
      else f.write("/model/" + n, p.value());
    }
    f.write("/model/decoder.extra.weight", Tensor::zeros(Shape{2}));
  }
  try {
    load_denoiser(dir + "/bad.h5");
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("missing (1)") && Catch::Contains("embed_style.bias"));
    CHECK_THAT(m, Catch::Contains("unexpected (1)") && Catch::Contains("decoder.extra.weight"));
    CHECK_THAT(m, Catch::Contains("wrong shape (1)") && Catch::Contains("input_process2.weight (file (3, 3), model (16, 36))"));
  }
  // A checkpoint of another configuration does not load into this model.
  DenoiserConfig other = c;
  other.text_dim = 5;
  Denoiser text_model(other, init);
  save_checkpoint(dir + "/text.h5", text_model);
  H5File f(dir + "/text.h5", H5File::Mode::Read);
  CHECK_THROWS_WITH(load_model_weights(f, model), Catch::Contains("does not match the model's"));
  // A config attribute that is not JSON, or names an unknown key, is an error naming the key.
  CHECK_THROWS_WITH(config_from_json("{\"latent_dimm\": 3}", "cfg"), Catch::Contains("unknown configuration key 'latent_dimm'"));
  CHECK_THROWS_WITH(config_from_json("{\"layers\": \"x\"}", "cfg"), Catch::Contains("'layers' has the wrong type"));
  // Keys YAML allows and JSON does not (a fuzz finding: yaml-cpp's own exception escaped).
  for (const char* bad : {"{[1, 2]: 3}", "{{\"a\": 1}: 2}", "{\"layers\": 1, &styles\": [\"A\"]}"})
  {
    CHECK_THROWS_AS(config_from_json(bad, "cfg"), Error);
    CHECK_THROWS_WITH(config_from_json(bad, "cfg"), Catch::StartsWith("cfg: "));
  }
  CHECK_THROWS_WITH(config_from_json("{\"n_poses\": 20}", "cfg"), Catch::Contains("multiple of attention_window"));
}
