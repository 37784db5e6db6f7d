// dg-eval fgd: the Fréchet distance (FGD, DeepGesture eq. 10) between two feature sets.
//   dg-eval fgd REAL.npy GENERATED.npy [--json F]
#include <cstdio>
#include <cxxopts.hpp>

#include "cli.hpp"
#include "eval/frechet.hpp"
#include "feature_sets.hpp"
#include "tensor/error.hpp"
#include "tensor/atomic_file.hpp"

namespace {
using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-eval fgd", "Fréchet distance between two (n, d) feature sets (.npy, float32 or float64)");
  opts.add_options()
    ("json", "also write {\"fgd\": ...} to this file", cxxopts::value<std::string>()->default_value(""))
    ("files", "REAL.npy GENERATED.npy", cxxopts::value<std::vector<std::string>>());
  opts.parse_positional({"files"});
  const auto args = cli::parse(opts, argc, argv,
                               {"REAL.npy GENERATED.npy [--json FILE]",
                                {"dg-eval fgd real_features.npy generated_features.npy   # prints fgd=12.345"},
                                "FGD = |mu_r - mu_g|^2 + Tr(S_r + S_g - 2 (S_r S_g)^1/2), covariances unbiased (n - 1)."});
  DG_CHECK(args.count("files") && args["files"].as<std::vector<std::string>>().size() == 2,
           "give two files: REAL.npy GENERATED.npy");
  const auto files = args["files"].as<std::vector<std::string>>();
  const FeatureMatrix real = read_feature_set(files[0]), gen = read_feature_set(files[1]);
  DG_CHECK(real.cols() == gen.cols(), files[0], " has ", real.cols(), "-d features but ", files[1], " has ", gen.cols(),
           "-d");
  const double fgd = frechet_distance(fit_gaussian(real, files[0]), fit_gaussian(gen, files[1]));
  const std::string json = args["json"].as<std::string>();
  char line[64];
  std::snprintf(line, sizeof line, "%.9g", fgd);
  if (!json.empty()) write_file_atomically(json, std::string("{\"fgd\": ") + line + "}\n");
  std::printf("fgd=%s\n", line);
  return 0;
}

cli::Register reg("fgd", "Fréchet distance between two feature sets (REAL.npy GENERATED.npy)", run);
}  // namespace
