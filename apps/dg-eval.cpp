// dg-eval: metrics of generated gesture motion. Subcommands: `learning` (does a checkpoint follow
// the speech and the emotion, measured from its sampled BVHs against a dataset's held-out clips).
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-eval", "metrics of generated gesture motion", argc, argv);
}
