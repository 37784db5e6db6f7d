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

namespace dg::prepare {

int run_synthetic(int argc, char** argv) {
  cxxopts::Options opts("dg-prepare --synthetic", "write a synthetic dataset (BVH + WAV + word timings)");
  opts.add_options()
    ("synthetic", "output folder", cxxopts::value<std::string>())
    ("seed", "random seed", cxxopts::value<uint64_t>()->default_value("1"))
    ("train-takes", "train takes per style", cxxopts::value<int>()->default_value("10"))
    ("valid-takes", "valid takes per style", cxxopts::value<int>()->default_value("1"))
    ("seconds", "length of each take", cxxopts::value<double>()->default_value("16"))
    ("skeleton", "rest-pose BVH for the offsets (default: ../shared/fixtures/skeleton/Geno_stance.bvh if present, "
                 "else built-in)", cxxopts::value<std::string>())
    ("h,help", "show this help");
  opts.allow_unrecognised_options();  // the dataset flags that may follow (-o, --styles, ...)
  auto args = opts.parse(argc, argv);
  if (args.count("help")) {
    std::printf("%s\n", opts.help().c_str());
    return 0;
  }
  DG_CHECK(args.count("synthetic"), "--synthetic needs a folder");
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
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %d synthetic takes (%.1f min, 6 styles, seed %llu, skeleton: %s) to %s in %.1f s\n", n,
              n * o.seconds / 60.0, static_cast<unsigned long long>(o.seed),
              o.skeleton_bvh.empty() ? "built-in" : o.skeleton_bvh.c_str(), dir.c_str(), s);
  return 0;
}

}  // namespace dg::prepare
