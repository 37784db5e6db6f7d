// dg-train under mpirun: N ranks at global batch B train the weights one process trains at B
// (every sample's draws are its own; only the order of the float sums differs), with shares
// even (-np 2) and uneven (-np 3), 1 thread per rank; a run resumes at another rank count; rank
// 0 alone prints and writes. Skipped when the build has no MPI (DG_MPI off).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "run_program.hpp"
#include "tensor/h5.hpp"
#include "tiny_dataset.hpp"

using namespace dg;
namespace fs = std::filesystem;

#ifdef DG_HAVE_MPI
namespace {

// Batch 7: shares 4 + 3 at -np 2 and 3 + 2 + 2 at -np 3; dropout 0.1 and both condition masks on.
std::string mpi_config(const std::string& dataset) {
  return "model:\n  motion_dim: 12\n  n_poses: 22\n  n_seed: 2\n  latent_dim: 32\n  style_latent: 8\n"
         "  audio_latent: 8\n  layers: 1\n  heads: 2\n  ff_size: 32\n  local_heads: 4\n  dropout: 0.1\n"
         "  styles: [A, B, C]\n"
         "data:\n  dataset: " + dataset + "\n  audio_feature: zeggs-logmel81\n  audio_dim: 5\n"
         "train:\n  batch_size: 7\n  lr: 1e-3\n  steps: 20\n  log_every: 1\n  val_every: 10\n  val_batches: 1\n"
         "  checkpoint_every: 10\n  keep_last: 3\n  p_style_mask: 0.3\n  p_seed_mask: 0.3\n  seed: 5\n";
}

// mpirun as root (CI runs as root) needs Open MPI's explicit consent.
// Under AddressSanitizer the ranks run without leak checks: Open MPI 4.1 loses about 20 kB in
// MPI_Finalize, in components it has already unloaded, which no suppression can match
// (tests/sanitizer/lsan.supp). The same code runs with leak checks in the one-process runs.
dgtest::ProgramResult mpirun(int ranks, const std::string& args) {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
#if defined(__SANITIZE_ADDRESS__)
  static const std::string asan_options = [] {
    const char* set = std::getenv("ASAN_OPTIONS");
    return (set && *set ? std::string(set) + ":" : std::string()) + "detect_leaks=0";
  }();
  setenv("ASAN_OPTIONS", asan_options.c_str(), 1);  // mpirun's ranks on this machine inherit it
#endif
  return dgtest::run_command(std::string(DG_MPIEXEC_PATH) + " --oversubscribe -np " + std::to_string(ranks) + " " +
                             DG_BINARY_DIR + "/dg-train " + args);
}

std::vector<double> losses_of(const std::string& log) {
  std::ifstream in(log);
  std::vector<double> out;
  for (std::string l; std::getline(in, l);) {
    const auto at = l.find("\"loss\": ");
    if (at != std::string::npos) out.push_back(std::stod(l.substr(at + 8)));
  }
  return out;
}

// The largest |a − b| over every weight of two checkpoints, and the largest |a|.
std::pair<double, double> weight_difference(const std::string& a, const std::string& b) {
  H5File fa(a, H5File::Mode::Read), fb(b, H5File::Mode::Read);
  const auto names = fa.datasets_below("/model");
  REQUIRE(!names.empty());
  REQUIRE(names == fb.datasets_below("/model"));
  double diff = 0, scale = 0;
  for (const auto& n : names) {
    const std::vector<real> va = fa.read(n).to_vector(), vb = fb.read(n).to_vector();
    REQUIRE(va.size() == vb.size());
    for (size_t i = 0; i < va.size(); ++i) {
      diff = std::max(diff, std::abs(static_cast<double>(va[i]) - vb[i]));
      scale = std::max(scale, std::abs(static_cast<double>(va[i])));
    }
  }
  return {diff, scale};
}

}  // namespace
#endif

TEST_CASE("dg-train: mpirun -np 2 and -np 3 train the weights of one process, and resume at another rank count",
          "[dg-train][mpi]") {
#ifndef DG_HAVE_MPI
  WARN("skipped: this build has no MPI (DG_MPI is off: install libopenmpi-dev and openmpi-bin, then reconfigure)");
#else
  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_tmp" / "dg_train_mpi";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "data.h5").string(), yaml = (dir / "mpi.yaml").string();
  dgtest::write_tiny_dataset(data);
  std::ofstream(yaml) << mpi_config(data);
  const auto out = [&](const std::string& name) { return (dir / name).string(); };
  const std::string cfg = yaml + " --threads 1 --set train.output_dir=";

  const auto one = dgtest::run_program("dg-train", cfg + out("one"));
  REQUIRE(one.exit_code == 0);
  const std::vector<double> one_losses = losses_of(out("one/train_log.jsonl"));
  REQUIRE(one_losses.size() == 20);

  // The stated tolerance: after 20 AdamW steps at lr 1e-3 the weights of N ranks are those of
  // one process to within lr / 10 (measured: 1.1e-5 at -np 3, 2.0e-5 at -np 2). The gradients
  // differ only by float rounding (sums over rows in another order), but AdamW's first steps
  // move a weight by about lr whatever the gradient's size, so rounding in a gradient near zero
  // moves its weight by a fraction of lr. A wrong draw or share would differ by far more: the
  // losses, one per step, agree to 1e-5 (the first steps exactly).
  constexpr double kWeightTolerance = 1e-4, kLossTolerance = 1e-5;
  for (int ranks : {2, 3}) {
    INFO(ranks << " ranks");
    const std::string run = "np" + std::to_string(ranks);
    const auto r = mpirun(ranks, cfg + out(run));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    // Rank 0 alone prints: the summary once.
    CHECK(r.output.find(std::to_string(ranks) + " ranks (MPI)") != std::string::npos);
    const auto first = r.output.find("trained 20 steps");
    REQUIRE(first != std::string::npos);
    CHECK(r.output.find("trained 20 steps", first + 1) == std::string::npos);
    const std::vector<double> losses = losses_of(out(run + "/train_log.jsonl"));
    REQUIRE(losses.size() == one_losses.size());
    for (size_t i = 0; i < losses.size(); ++i) CHECK(std::abs(losses[i] - one_losses[i]) <= kLossTolerance);
    const auto [diff, scale] = weight_difference(out("one/ckpt-00000020.h5"), out(run + "/ckpt-00000020.h5"));
    INFO("max |w1 - wN| = " << diff << " (max |w| = " << scale << ")");
    CHECK(diff <= kWeightTolerance);
    CHECK(scale > 0.1);  // the weights are not all tiny: the tolerance means something
  }

  // A run stopped at step 10 under 3 ranks continues under 2 (the checkpoint is a one-process
  // one: weights, AdamW, generator, data order) to the same weights.
  fs::create_directories(out("resumed"));
  fs::copy_file(out("np3/ckpt-00000010.h5"), out("resumed/ckpt-00000010.h5"));
  const auto resumed = mpirun(2, cfg + out("resumed") + " --resume");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.output.find("resumed from") != std::string::npos);
  CHECK(weight_difference(out("one/ckpt-00000020.h5"), out("resumed/ckpt-00000020.h5")).first <= kWeightTolerance);
#endif
}
