// dg-train: trains the denoiser on a dg-prepare dataset (docs/configuration.md). The training run is the
// default subcommand (apps/dg-train/train.cpp).
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-train", "train the gesture diffusion model on a prepared dataset", argc, argv);
}
