#include "held_out_flags.hpp"

#include "cli.hpp"
#include "settings_flags.hpp"

namespace dg {

void add_held_out_flags(cxxopts::Options& opts, const std::string& seed_help, const std::string& bvh_names) {
  opts.add_options()
    ("dataset", "dg-prepare dataset (HDF5) whose held-out (valid) clips are sampled", cxxopts::value<std::string>())
    ("out-dir", "keep the sampled BVHs here (" + bvh_names + "); default: a temporary folder",
     cxxopts::value<std::string>()->default_value(""))
    ("json", "also write the figures as JSON", cxxopts::value<std::string>()->default_value(""))
    ("max-clips", "sample only the first N held-out clips (0 = all)", cxxopts::value<int64_t>()->default_value("0"));
  cli::add_seed_option(opts, seed_help, "0");
  add_settings_flags(opts);
}

HeldOutSampling read_held_out_flags(const cxxopts::ParseResult& args) {
  HeldOutSampling h;
  h.settings = read_settings_flags(args);
  h.checkpoint = args["checkpoint"].as<std::string>();
  DG_USAGE_CHECK(args.count("dataset"), "--dataset DATASET.h5 is required");
  h.dataset = args["dataset"].as<std::string>();
  h.seed = args["seed"].as<uint64_t>();
  h.max_clips = args["max-clips"].as<int64_t>();
  DG_USAGE_CHECK(h.max_clips >= 0, "--max-clips must be >= 0, got ", h.max_clips);
  h.out_dir = args["out-dir"].as<std::string>();
  h.json = args["json"].as<std::string>();
  return h;
}

}  // namespace dg
