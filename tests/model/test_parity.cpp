// Parity with the PyTorch reference (tests/reference/denoiser_ref.py): the same checkpoint
// and inputs must give the same prediction, loss, parameter gradients and AdamW trajectory.
#include <cmath>

#include "autograd/ops.hpp"
#include "common/python_reference.hpp"
#include "common/test_configs.hpp"
#include "nn/denoiser.hpp"
#include "nn/adamw.hpp"
#include "nn/checkpoint.hpp"
#include "diffusion/forward_file.hpp"
#include "diffusion/gaussian.hpp"

using namespace dg;
using dgtest::random_input;
using dgtest::random_normal;

namespace {
// tests/reference/denoiser_ref.py with its own 2 threads; returns its exit status.
int run_denoiser_reference(const std::string& args) {
  return dgtest::run_python_reference("denoiser_ref.py", "--threads 2 " + args);
}

void write_input(const std::string& path, const DenoiserInput& in, const Tensor& target) {
  H5File f(path, H5File::Mode::Create);
  write_denoiser_input(f, in, target);
}

// Runs dg-forward's code path and the reference on the same files; compares everything.
void check_parity(const DenoiserConfig& c, const std::string& name, int64_t B, bool force_mask, bool explicit_masks) {
  const std::string dir = dgtest::fresh_scratch_dir("parity_" + name);
  Generator init(1234);
  Denoiser model(c, init);
  save_checkpoint(dir + "/ck.h5", model);
  DenoiserInput in = random_input(c, B, 99);
  in.force_mask = force_mask;
  if (explicit_masks) {
    in.style_keep = Tensor::full(Shape{B}, 1);
    in.seed_keep = Tensor::full(Shape{B}, 1);
    in.style_keep[0] = 0;
    in.seed_keep[B - 1] = 0;
  }
  const Tensor target = random_normal(Shape{B, c.n_poses, c.motion_dim}, 7, 2.0);
  write_input(dir + "/in.h5", in, target);
  run_forward_file(dir + "/ck.h5", dir + "/in.h5", dir + "/ours.h5", true);
  REQUIRE(run_denoiser_reference("--checkpoint " + dir + "/ck.h5 --input " + dir + "/in.h5 --output " + dir + "/ref.h5 --grad") == 0);

  H5File ours(dir + "/ours.h5", H5File::Mode::Read), ref(dir + "/ref.h5", H5File::Mode::Read);
  const Tensor a = ours.read("/x0_hat"), b = ref.read("/x0_hat");
  REQUIRE(a.shape() == b.shape());
  double fwd = 0;
  for (int64_t i = 0; i < a.numel(); ++i) fwd = std::max(fwd, double(std::abs(a[i] - b[i])));
  INFO(name << ": forward max |ours − torch| = " << fwd);
  CHECK(fwd <= 1e-4);
  const double la = ours.read("/loss").item(), lb = ref.read("/loss").item();
  INFO(name << ": loss ours " << la << " torch " << lb);
  CHECK(std::abs(la - lb) <= 1e-5 * std::abs(lb));
  double worst = 0;
  std::string worst_name;
  for (auto& [pname, p] : model.named_parameters()) {
    const Tensor ga = ours.read("/grad/" + pname), gb = ref.read("/grad/" + pname);
    REQUIRE(ga.shape() == gb.shape());
    double scale = 0, diff = 0;
    for (int64_t i = 0; i < gb.numel(); ++i) {
      scale = std::max(scale, double(std::abs(gb[i])));
      diff = std::max(diff, double(std::abs(ga[i] - gb[i])));
    }
    const double rel = scale > 0 ? diff / scale : diff;
    if (rel > worst) worst = rel, worst_name = pname;
  }
  INFO(name << ": worst gradient " << worst_name << " max diff / max |torch| = " << worst);
  CHECK(worst <= 1e-4);
}
}  // namespace

TEST_CASE("parity with PyTorch: the full DSG model (no text), forward, loss and every gradient") {
  SKIP_WITHOUT_TORCH();
  check_parity(DenoiserConfig{}, "dsg", 2, false, false);
}

TEST_CASE("parity with PyTorch: the full DeepGesture model (text 300)") {
  SKIP_WITHOUT_TORCH();
  DenoiserConfig c;
  c.text_dim = 300;
  check_parity(c, "text", 2, false, false);
}

TEST_CASE("parity with PyTorch: force_mask (the unconditional pass), full widths, 2 layers") {
  SKIP_WITHOUT_TORCH();
  DenoiserConfig c;
  c.layers = 2;
  check_parity(c, "force_mask", 2, true, false);
}

TEST_CASE("parity with PyTorch: explicit per-sample masks and force_mask at a small size with text") {
  SKIP_WITHOUT_TORCH();
  DenoiserConfig t = dgtest::gradcheck_config(5);
  check_parity(t, "masks", 3, false, true);
  check_parity(t, "small_force_mask", 3, true, false);
}

TEST_CASE("parity with PyTorch: losses of 5 AdamW steps") {
  SKIP_WITHOUT_TORCH();
  DenoiserConfig c;  // full widths with text, one layer (the optimiser, not the depth, is tested)
  c.layers = 1;
  c.text_dim = 300;
  const std::string dir = dgtest::fresh_scratch_dir("parity_adamw");
  Generator init(77);
  Denoiser model(c, init);
  model.eval();
  save_checkpoint(dir + "/ck.h5", model);
  const int64_t B = 2;
  DenoiserInput in = random_input(c, B, 5);
  const Tensor target = random_normal(Shape{B, c.n_poses, c.motion_dim}, 8, 1.5);
  write_input(dir + "/in.h5", in, target);
  REQUIRE(run_denoiser_reference("--checkpoint " + dir + "/ck.h5 --input " + dir + "/in.h5 --output " + dir +
                        "/ref.h5 --adamw-steps 5 --lr 1e-3 --weight-decay 0.01") == 0);
  AdamWOptions o;
  o.lr = 1e-3;
  o.weight_decay = 0.01;
  AdamW opt(model.named_parameters(), o);
  Generator gen(0);
  std::vector<double> ours;
  for (int step = 0; step < 5; ++step) {
    opt.zero_grad();
    Var loss = x0_loss(model.forward(in, gen), target);
    loss.backward();
    ours.push_back(loss.item());
    opt.step();
  }
  H5File ref(dir + "/ref.h5", H5File::Mode::Read);
  const std::vector<double> theirs = ref.read_f64("/adamw_losses");
  REQUIRE(theirs.size() == 5);
  for (int i = 0; i < 5; ++i) {
    INFO("step " << i << ": ours " << ours[i] << " torch " << theirs[i]);
    CHECK(std::abs(ours[i] - theirs[i]) <= 1e-5 * std::abs(theirs[i]));
  }
  CHECK(ours[4] < ours[0]);  // the steps actually train
}
