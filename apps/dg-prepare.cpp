// dg-prepare: turns motion capture, speech and transcripts into what training and inspection
// need. Subcommands live in apps/dg-prepare/ (one file each) and register themselves.
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-prepare", "build datasets and inspect the feature representations", argc, argv);
}
