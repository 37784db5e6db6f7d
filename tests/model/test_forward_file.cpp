// The dg-forward contract: inputs checked with errors naming the datasets, outputs written.
#include "autograd/ops.hpp"
#include "common/python_reference.hpp"
#include "common/test_configs.hpp"
#include "nn/denoiser.hpp"
#include "nn/checkpoint.hpp"
#include "diffusion/forward_file.hpp"
#include "diffusion/gaussian.hpp"

using namespace dg;
using dgtest::random_input;
using dgtest::random_normal;

TEST_CASE("dg-forward: missing datasets and wrong shapes are errors naming them") {
  const std::string dir = dgtest::fresh_scratch_dir("forward_file_errors");
  const DenoiserConfig c = dgtest::gradcheck_config(5);
  Generator init(1);
  Denoiser model(c, init);
  save_checkpoint(dir + "/ck.h5", model);
  {
    H5File f(dir + "/missing.h5", H5File::Mode::Create);
    f.write("/x_t", random_normal(Shape{2, 22, 13}, 1));
    f.write("/style", Tensor::zeros(Shape{2, 6}));
  }
  CHECK_THROWS_WITH(run_forward_file(dir + "/ck.h5", dir + "/missing.h5", dir + "/out.h5", false),
                    Catch::Contains("missing input datasets: t seed audio text"));
  DenoiserInput in = random_input(c, 2, 3);
  in.audio = random_normal(Shape{2, 22, 9}, 4);
  in.seed = random_normal(Shape{2, 3, 13}, 4);
  {
    H5File f(dir + "/shapes.h5", H5File::Mode::Create);
    write_denoiser_input(f, in, Tensor());
  }
  try {
    run_forward_file(dir + "/ck.h5", dir + "/shapes.h5", dir + "/out.h5", false);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("seed: got (2, 3, 13), expected (2, 2, 13)") &&
                                          Catch::Contains("audio: got (2, 22, 9), expected (2, 22, 7)"));
  }
  DenoiserInput good = random_input(c, 2, 3);
  {
    H5File f(dir + "/good.h5", H5File::Mode::Create);
    write_denoiser_input(f, good, Tensor());
  }
  CHECK_THROWS_WITH(run_forward_file(dir + "/ck.h5", dir + "/good.h5", dir + "/out.h5", true),
                    Catch::Contains("--grad needs a target"));
}

TEST_CASE("dg-forward: eval-mode prediction, loss and gradients equal the in-process model") {
  const std::string dir = dgtest::fresh_scratch_dir("forward_file_values");
  const DenoiserConfig c = dgtest::gradcheck_config(0);
  Generator init(2);
  Denoiser model(c, init);
  save_checkpoint(dir + "/ck.h5", model);
  DenoiserInput in = random_input(c, 3, 5);
  in.force_mask = true;
  const Tensor target = random_normal(Shape{3, 22, 13}, 6);
  {
    H5File f(dir + "/in.h5", H5File::Mode::Create);
    write_denoiser_input(f, in, target);
  }
  run_forward_file(dir + "/ck.h5", dir + "/in.h5", dir + "/out.h5", true);
  model.eval();
  Generator gen(0);
  Var x0 = model.forward(in, gen);
  Var loss = x0_loss(x0, target);
  loss.backward();
  H5File out(dir + "/out.h5", H5File::Mode::Read);
  const Tensor got = out.read("/x0_hat");
  for (int64_t i = 0; i < got.numel(); ++i) REQUIRE(got[i] == x0.value()[i]);
  CHECK(out.read("/loss").item() == loss.item());
  for (auto& [n, p] : model.named_parameters()) {
    const Tensor g = out.read("/grad/" + n);
    REQUIRE(g.shape() == p.shape());
    for (int64_t i = 0; i < g.numel(); ++i) REQUIRE(g[i] == p.grad()[i]);
  }
}
