// dg-eval: metrics of generated gesture motion, from the files alone (docs/eval.md).
//   (default)         --real DIR --generated DIR: FGD, MSE per emotion, motion statistics
//   fgd               the Fréchet distance of two .npy feature sets
//   learning          does a checkpoint follow the speech and the emotion (samples the held-out clips)
//   sample-and-score  sample the held-out speeches and score them against the recordings
//   train-encoder     the gesture autoencoder for FGD in a learned space
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-eval", "metrics of generated gesture motion", argc, argv);
}
