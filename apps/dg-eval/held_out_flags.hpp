// The options dg-eval's learning and sample-and-score share: a dataset whose held-out (valid)
// clips are sampled with a checkpoint (settings_flags: sampler, guidance, decoding, threads),
// the first seed, how many clips, where the BVHs go and the JSON report. Declared and checked
// here once.
#pragma once
#include <cxxopts.hpp>

#include <cstdint>
#include <string>

#include "sample_job.hpp"

namespace dg {

struct HeldOutSampling {
  SampleSettings settings;
  std::string checkpoint;  // required
  std::string dataset;
  uint64_t seed = 0;
  int64_t max_clips = 0;  // 0 = every held-out clip
  std::string out_dir;    // "" = a temporary folder
  std::string json;       // "" = no JSON file
};

// What the commands' --help shows before "[options]".
inline constexpr const char* kHeldOutSynopsis = "--checkpoint CK.h5 --dataset DATASET.h5 [options]";

// `seed_help` says how the command seeds its samples; `bvh_names` how it names them
// ("<clip>_<emotion>.bvh").
void add_held_out_flags(cxxopts::Options& opts, const std::string& seed_help, const std::string& bvh_names);
// Usage errors name the option; applies --threads.
HeldOutSampling read_held_out_flags(const cxxopts::ParseResult& args);

}  // namespace dg
