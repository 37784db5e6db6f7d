// dg-sample: speech (+ transcript) + emotion -> BVH motion with a trained checkpoint. The
// default subcommand samples one file; `batch` runs a CSV of jobs with one model load.
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-sample", "speech + emotion -> gesture motion (BVH)", argc, argv);
}
