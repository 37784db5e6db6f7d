// dg-bench: performance measurements. Each benchmark is a subcommand defined in bench/ that
// registers itself (e.g. `dg-bench gemm`, `dg-bench model`).
#include "cli.hpp"

int main(int argc, char** argv) {
  return dg::cli::dispatch("dg-bench", "measure kernels, the model and the pipeline against the reference", argc, argv);
}
