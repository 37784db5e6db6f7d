// dg-prepare --synthetic DIR: a small synthetic ZeroEGGS-like dataset (BVH + WAV + word timings)
// with known structure (see src/data/synthetic_dataset.hpp).
#include "synthetic.hpp"

#include <cxxopts.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "data/synthetic_dataset.hpp"
#include "tensor/error.hpp"
#include "tensor/timing.hpp"

namespace dg::prepare {

void add_synthetic_flags(cxxopts::Options& opts) {
  cli::add_seed_option(opts, "synthetic: random seed", "1", "synthetic");
  opts.add_options("synthetic")
    ("train-takes", "synthetic: train takes per style (>= 1)", cxxopts::value<int>()->default_value("10"))
    ("valid-takes", "synthetic: valid takes per style (>= 0)", cxxopts::value<int>()->default_value("1"))
    ("seconds", "synthetic: length of each take", cxxopts::value<double>()->default_value("16"))
    ("skeleton", "synthetic: rest-pose BVH for the offsets (default: ../shared/fixtures/skeleton/Geno_stance.bvh "
                 "if present, else built-in)", cxxopts::value<std::string>());
}

void run_synthetic(const cxxopts::ParseResult& args) {
  DG_USAGE_CHECK(args["train-takes"].as<int>() >= 1, "--train-takes must be >= 1, got ", args["train-takes"].as<int>());
  DG_USAGE_CHECK(args["valid-takes"].as<int>() >= 0, "--valid-takes must be >= 0, got ", args["valid-takes"].as<int>());
  DG_USAGE_CHECK(args["seconds"].as<double>() >= 1 && args["seconds"].as<double>() <= 3600,
                 "--seconds must be in [1, 3600], got ", args["seconds"].as<double>());
  SyntheticOptions o;
  o.seed = args["seed"].as<uint64_t>();
  o.train_takes_per_style = args["train-takes"].as<int>();
  o.valid_takes_per_style = args["valid-takes"].as<int>();
  o.seconds = args["seconds"].as<double>();
  if (args.count("skeleton")) {
    o.skeleton_bvh = args["skeleton"].as<std::string>();
  } else {
    // Beside the project checkout (../shared), seen from the working directory or from the
    // program in <root>/build.
    namespace fs = std::filesystem;
    const fs::path rel = fs::path("shared") / "fixtures" / "skeleton" / "Geno_stance.bvh";
    std::error_code ec;
    const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    for (const fs::path& c : {fs::path("..") / rel, exe_dir / ".." / ".." / rel})
      if (o.skeleton_bvh.empty() && fs::is_regular_file(c)) o.skeleton_bvh = fs::weakly_canonical(c).string();
  }
  const std::string dir = args["synthetic"].as<std::string>();
  const auto t0 = std::chrono::steady_clock::now();
  const int n = write_synthetic_dataset(dir, o);
  const double s = seconds_since(t0);
  std::printf("wrote %d synthetic takes (%.1f min, 6 styles, seed %llu, skeleton: %s) to %s in %.1f s\n", n,
              n * o.seconds / 60.0, static_cast<unsigned long long>(o.seed),
              o.skeleton_bvh.empty() ? "built-in" : o.skeleton_bvh.c_str(), dir.c_str(), s);
}

}  // namespace dg::prepare
