// dg-import: a DSG-form .pt written by PyTorch (tests/reference/dsg_pt.py: the bare state_dict of
// nn.Parameters and buffers, file object, cuda:0 storages) imports into a checkpoint dg-sample
// loads, and our forward on it equals the PyTorch model's.
#include <catch2/catch.hpp>

#include "common/python_reference.hpp"
#include "common/tensor_compare.hpp"
#include "common/test_configs.hpp"
#include "dsg_import.hpp"
#include "nn/config_json.hpp"
#include "diffusion/forward_file.hpp"
#include "sampling_model.hpp"
#include "tensor/h5.hpp"

using namespace dg;

namespace {

const std::string kStats = std::string(DG_FIXTURES_DIR) + "/stats";
const std::string kSkeleton = std::string(DG_FIXTURES_DIR) + "/zeggs_take/067_Speech_2_x_1_0.bvh";

bool fixtures_present() { return std::filesystem::exists(kStats + "/dsg_mean.npz") && std::filesystem::exists(kSkeleton); }

// Writes the .pt and PyTorch's prediction for `in`; returns the directory.
std::string write_pt(const DenoiserConfig& c, const std::string& name, const std::string& naming, const DenoiserInput& in) {
  const std::string dir = dgtest::fresh_scratch_dir("dsg_import_" + name);
  {
    H5File f(dir + "/in.h5", H5File::Mode::Create);
    write_denoiser_input(f, in, Tensor());
  }
  const std::string args = "--config '" + config_to_json(c) + "' --out " + dir + "/model.pt --input " + dir +
                           "/in.h5 --output " + dir + "/ref.h5 --naming " + naming;
  REQUIRE(dgtest::run_python_reference("dsg_pt.py", args) == 0);
  return dir;
}

void check_import(const DenoiserConfig& c, const std::string& name, TorchModelNaming naming) {
  const DenoiserInput in = dgtest::random_input(c, 2, 17);
  const std::string dir = write_pt(c, name, naming == TorchModelNaming::Dsg ? "dsg" : "deepgesture", in);
  DsgImportOptions o;
  o.checkpoint = dir + "/model.pt";
  o.stats = kStats;
  o.skeleton = kSkeleton;
  o.output = dir + "/imported.h5";
  o.naming = naming;
  const DsgImportResult r = import_torch_denoiser(o);
  CHECK(config_to_json(r.config) == config_to_json(c));
  CHECK(r.buffers == 3);

  // dg-sample's loader takes it as it is.
  const SamplingModel m = load_sampling_model(o.output);
  CHECK(m.stats.dim() == c.motion_dim);
  CHECK(m.skeleton.joints() == 75);
  CHECK(m.speech == SpeechSource::Precomputed);
  CHECK(r.parameters == m.model->parameter_count());

  run_forward_file(o.output, dir + "/in.h5", dir + "/ours.h5", false);
  H5File ours(dir + "/ours.h5", H5File::Mode::Read), ref(dir + "/ref.h5", H5File::Mode::Read);
  const Tensor a = ours.read("/x0_hat"), b = ref.read("/x0_hat");
  REQUIRE(a.shape() == b.shape());
  const double diff = dgtest::max_abs_diff(a, b);
  INFO(name << ": forward max |ours − torch| = " << diff);
  CHECK(diff <= 1e-4);  // the parity tests' forward tolerance
}

}  // namespace

TEST_CASE("dg-import dsg: DSG's form of the full model (cuda:0 Parameters through a file object) matches PyTorch") {
  SKIP_WITHOUT_TORCH();
  if (!fixtures_present()) {
    WARN("skipped: " << kStats << " or " << kSkeleton << " is absent");
    return;
  }
  check_import(DenoiserConfig{}, "dsg", TorchModelNaming::Dsg);
}

TEST_CASE("dg-import deepgesture: OHGesture's prefixes with text and DSG names refused listing every mismatch") {
  SKIP_WITHOUT_TORCH();
  if (!fixtures_present()) {
    WARN("skipped: fixtures absent");
    return;
  }
  DenoiserConfig c;
  c.text_dim = 300;
  c.layers = 2;
  check_import(c, "deepgesture", TorchModelNaming::DeepGesture);

  // The same DeepGesture file read with DSG's names: one error naming each missing module.
  DsgImportOptions o;
  const DenoiserInput in = dgtest::random_input(c, 1, 3);
  const std::string dir = write_pt(c, "deepgesture_as_dsg", "deepgesture", in);
  o.checkpoint = dir + "/model.pt";
  o.stats = kStats;
  o.skeleton = kSkeleton;
  o.output = dir + "/never.h5";
  try {
    import_torch_denoiser(o);
    FAIL("an OHGesture state_dict was accepted under DSG's names");
  } catch (const Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("missing (6)") != std::string::npos);
    CHECK(msg.find("embed_style.weight") != std::string::npos);
    CHECK(msg.find("unexpected") != std::string::npos);
    CHECK(msg.find("seed_gesture_linear.weight") != std::string::npos);
    CHECK(msg.find("dg-import deepgesture") != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(o.output));
}
