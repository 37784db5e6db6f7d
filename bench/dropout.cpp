// dg-bench dropout: the cost of making a dropout mask (tensor/dropout_mask.hpp), ns per element
// on one thread, for every kernel variant this CPU runs (tensor/cpu_isa.hpp) and the scalar
// reference keep(i), beside PyTorch's Bernoulli draw of the same size in the same run.
//
// The fill lengths are the model's: an attention pair's (L, L) probabilities (L = 89), a GELU
// block of 1024 and a LayerNorm row of 256; a DSG training step (batch 64) makes about 2·10⁸ mask
// elements (forward and the backward's regeneration).
#include <cmath>
#include <cstdio>
#include <cxxopts.hpp>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "cli.hpp"
#include "tensor/cpu_isa.hpp"
#include "tensor/dropout_mask.hpp"
#include "tensor/threads.hpp"

namespace {
using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench dropout", "ns per element of a dropout mask, per kernel variant, vs PyTorch");
  bench::add_no_torch_option(opts);
  const auto args = cli::parse(opts, argc, argv, {"[options]", {"dg-bench dropout", "DG_FORCE_ISA=avx2 dg-bench dropout"},
                                                  "One thread (fixed); p = 0.1, the model's dropout."});
  set_num_threads(1);
  Generator g(1);
  const DropoutMask mask = DropoutMask::draw(g, 0.1, true);
  const int64_t total = 64 * 7921;  // elements per timed call: 64 attention pairs' worth
  std::vector<real> out(static_cast<size_t>(total));  // (total,) the mask values

  std::string keys;
  std::printf("%-28s %10s %10s %10s\n", "ns per element", "89x89", "1024", "256");
  double best = NAN;
  for (Isa isa : available_isas()) {
    double ns[3];
    const int64_t lengths[3] = {7921, 1024, 256};
    for (int l = 0; l < 3; ++l) {
      const int64_t len = lengths[l], calls = total / len;
      const double s = bench::time_per_call([&] {
        for (int64_t c = 0; c < calls; ++c) mask.fill(c * len, len, out.data() + c * len, isa);
      }, 0.3);
      ns[l] = 1e9 * s / static_cast<double>(calls * len);
    }
    std::printf("%-28s %10.3f %10.3f %10.3f%s\n", isa_name(isa), ns[0], ns[1], ns[2], isa == active_isa() ? "  (active)" : "");
    keys += "mask_ns_per_element_" + std::string(isa_name(isa)) + "=" + std::to_string(ns[0]) + "\n";
    if (isa == active_isa()) best = ns[0];
  }
  volatile int64_t sink = 0;
  const double s_keep = bench::time_per_call([&] {
    int64_t kept = 0;
    for (int64_t i = 0; i < 7921; ++i) kept += mask.keep(i);
    sink = sink + kept;
  }, 0.3);
  const double keep_ns = 1e9 * s_keep / 7921;
  std::printf("%-28s %10.3f\n", "scalar keep(i) (reference)", keep_ns);
  keys += "mask_ns_per_element_keep=" + std::to_string(keep_ns) + "\n";

  double torch_ns = NAN;
  if (!args.count("no-torch") && bench::torch_available())
    torch_ns = bench::parse_value(bench::run_reference("dropout.py", std::to_string(total)), "mask_ns_per_element");
  std::printf("%-28s %10.3f   ours (active) / torch %.2fx\n", "torch bernoulli_ (1 thread)", torch_ns, best / torch_ns);
  keys += "torch_mask_ns_per_element=" + std::to_string(torch_ns) + "\n";
  std::printf("%s", keys.c_str());
  return 0;
}

const dg::cli::Register reg("dropout", "ns per element of a dropout mask per kernel variant vs PyTorch", run);
}  // namespace
