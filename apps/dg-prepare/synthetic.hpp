// `dg-prepare --synthetic DIR` lives in synthetic.cpp; the default subcommand (dataset.cpp)
// hands the flag to it.
#pragma once
#include <cxxopts.hpp>

namespace dg::prepare {

// The synthetic-data flags (added to the dataset command's options, group "synthetic").
void add_synthetic_flags(cxxopts::Options& opts);
// Checks the flags (usage errors name them) and writes DIR/{train,valid}/….
void run_synthetic(const cxxopts::ParseResult& args);

}  // namespace dg::prepare
