// `dg-prepare --synthetic DIR` lives in synthetic.cpp; the default subcommand (dataset.cpp)
// hands the flag to it.
#pragma once
#include <string>

namespace dg::prepare {

// Parses the synthetic-data flags from argv and writes DIR/{train,valid}/…; returns the exit code.
int run_synthetic(int argc, char** argv);

}  // namespace dg::prepare
