// The flags dg-sample's single-file and batch modes share (checkpoint, sampler, guidance,
// decoding, threads), added to a cxxopts::Options and read back into SampleSettings.
#pragma once
#include <cxxopts.hpp>

#include "sample_job.hpp"

namespace dg {

void add_settings_flags(cxxopts::Options& opts);
// The help note on the options marked "*" (for the programs' usage notes).
inline constexpr const char* kRecommendedSettingsNote =
    "*: where the checkpoint recommends another value (the sample section of its training configuration),\n"
    "   that is the default; an option given on the command line always wins.";
// Checks ranges (errors are usage errors naming the flag) and applies --threads.
SampleSettings read_settings_flags(const cxxopts::ParseResult& args);

}  // namespace dg
