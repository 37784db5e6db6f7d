// dg-sample: speech (+ transcript) + emotion -> BVH motion with a trained checkpoint (SPEC §4,
// §6). The default subcommand samples one file; `batch` runs a CSV of jobs with one model load.
#include <malloc.h>

#include "cli.hpp"

int main(int argc, char** argv) {
  // Every sampling step allocates and frees the same few hundred-kilobyte activations. glibc
  // serves those with fresh mmap'd pages (page faults and zeroing on every step: half the time
  // of a forward); keeping them in the heap lets each step reuse the previous step's memory.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return dg::cli::dispatch("dg-sample", "speech + emotion -> gesture motion (BVH)", argc, argv);
}
