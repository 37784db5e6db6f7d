// dg-import: models trained elsewhere, turned into our checkpoints. Subcommands live in
// apps/dg-import/ (one file each) and register themselves.
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-import", "turn PyTorch-trained models into DeepGesture checkpoints", argc, argv);
}
