// The flags dg-sample's single-file and batch modes share (checkpoint, sampler, guidance,
// decoding, threads), added to a cxxopts::Options and read back into SampleSettings.
#pragma once
#include <cxxopts.hpp>

#include "sample_job.hpp"

namespace dg {

void add_settings_flags(cxxopts::Options& opts);
// Checks ranges; errors name the flag.
SampleSettings read_settings_flags(const cxxopts::ParseResult& args);
// --threads (0 = the default) applied to the thread pool.
void apply_threads_flag(const cxxopts::ParseResult& args);

}  // namespace dg
