// dg-bench gemm: GFLOP/s of the model's GEMM shapes at 1 and 2 threads, beside PyTorch;
// our float32 kernel and, on a CPU with AVX512-BF16, the bf16 one (VDPBF16PS, float32
// accumulation; its inputs rounded to bf16 in the timed call) in the same run.
//
// The shapes are those of one denoiser step (SPEC §1) for B windows:
//   ffn.linear1 fwd   (B·89)×256 · 256×1024      ffn.linear1 dX   (B·89)×1024 · 1024×256
//   ffn.linear1 dW    1024×(B·89) · (B·89)×256
//   poseEmbedding fwd (B·88)×1141 · 1141×256     poseFinal dX / poseEmbedding dW: the transposes
// The inference (packed) table adds WavLM-Large's products at the 219 frames of a 4.4 s window.
#include <cstdio>
#include <cmath>
#include <cxxopts.hpp>
#include <sstream>

#include "bench_util.hpp"
#include "cli.hpp"
#include "tensor/gemm.hpp"
#include "tensor/gemm_bf16.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {
using namespace dg;

struct GemmShape {
  std::string name;
  bool ta, tb;
  int64_t M, N, K;
};

std::vector<GemmShape> model_shapes(int64_t B) {
  const int64_t t = B * 89, f = B * 88;
  const std::string b = "B=" + std::to_string(B) + " ";
  return {
      {b + "linear1 fwd  (B·89×256)·(256×1024)", false, true, t, 1024, 256},
      {b + "linear1 dX   (B·89×1024)·(1024×256)", false, false, t, 256, 1024},
      {b + "linear1 dW   (1024×B·89)·(B·89×256)", true, false, 1024, 256, t},
      {b + "pose fwd     (B·88×1141)·(1141×256)", false, true, f, 256, 1141},
      {b + "pose dX      (B·88×256)·(256×1141)", false, false, f, 1141, 256},
      {b + "pose dW      (256×B·88)·(B·88×1141)", true, false, 256, 1141, f},
  };
}

// GFLOP/s of wall time and, when `cpu` is given, per second of process CPU time (at 1 thread:
// the kernel's speed while it runs, far less distorted by other processes than wall time).
double gflops_of(const GemmShape& s, Precision precision, double* cpu = nullptr) {
  Generator g(1);
  Tensor A = Tensor::empty({s.M * s.K}), B = Tensor::empty({s.K * s.N}), C = Tensor::zeros({s.M * s.N});
  g.normal(A.data(), A.numel());
  g.normal(B.data(), B.numel());
  using Product = void (*)(bool, bool, int64_t, int64_t, int64_t, const real*, const real*, real, real*);
  const Product product = precision == Precision::BF16 ? &gemm_bf16 : static_cast<Product>(&gemm);
  auto call = [&] { product(s.ta, s.tb, s.M, s.N, s.K, A.data(), B.data(), 0, C.data()); };
  const double flop = 2.0 * s.M * s.N * s.K;
  const double sec = bench::time_per_call(call, 0.4);
  if (cpu) {
    int64_t calls = 0;
    const double c0 = process_cpu_seconds();
    double used = 0;
    do {
      call();
      ++calls;
      used = process_cpu_seconds() - c0;
    } while (used < 0.3);
    *cpu = flop * calls / used / 1e9;
  }
  return flop / sec / 1e9;
}

// The inference products x · Wᵀ of one eval forward (rows = B·89 tokens), through the general
// GEMM (which packs W on every call) and through gemm_packed (W packed once, as the sampler has it).
struct LinearShape {
  const char* name;
  int64_t N, K;
};
constexpr LinearShape kLinearShapes[] = {{"in_proj   ·(256→768)", 768, 256},  {"out_proj  ·(256→256)", 256, 256},
                                         {"linear1   ·(256→1024)", 1024, 256}, {"linear2   ·(1024→256)", 256, 1024},
                                         {"pose      ·(1141→256)", 256, 1141}, {"poseFinal ·(256→1141)", 1141, 256}};

// WavLM-Large's products for one 4.4 s window (219 frames; dg-bench wavlm times the whole model).
constexpr LinearShape kWavLMShapes[] = {{"qkv       ·(1024→3072)", 3072, 1024}, {"out_proj  ·(1024→1024)", 1024, 1024},
                                        {"fc1       ·(1024→4096)", 4096, 1024}, {"fc2       ·(4096→1024)", 1024, 4096}};

void packed_table(bool bf16) {
  std::printf("\ninference x·Wᵀ (GFLOP/s, 2 threads)        %10s %10s %8s %10s %8s\n", "gemm", "packed", "ratio",
              "bf16 pack", "vs pack");
  struct Row {
    int64_t M;
    const char* label;  // "B=1", "B=2" (denoiser batches of 89 tokens) or "WavLM" (219 frames)
    const LinearShape& s;
  };
  std::vector<Row> rows;
  for (int64_t B : {1, 2})
    for (const LinearShape& s : kLinearShapes) rows.push_back({B * 89, B == 1 ? "B=1" : "B=2", s});
  for (const LinearShape& s : kWavLMShapes) rows.push_back({219, "WavLM", s});
  for (const Row& row : rows) {
    const LinearShape& s = row.s;
    const int64_t M = row.M;
    Generator g(2);
    Tensor A = Tensor::empty({M, s.K}), W = Tensor::empty({s.N, s.K}), C = Tensor::empty({M, s.N});
    g.normal(A.data(), A.numel());
    g.normal(W.data(), W.numel());
    const PackedMatrix P(W.data(), s.N, s.K);
    const double flop = 2.0 * M * s.N * s.K;
    const double t_gemm = bench::time_per_call([&] { gemm(false, true, M, s.N, s.K, A.data(), W.data(), 0, C.data()); }, 0.3);
    const double t_pack = bench::time_per_call([&] { gemm_packed(M, A.data(), s.K, P, nullptr, C.data(), s.N); }, 0.3);
    double t_bf16 = NAN;
    if (bf16) {
      const PackedMatrix Pb(W.data(), s.N, s.K, Precision::BF16);
      t_bf16 = bench::time_per_call([&] { gemm_packed(M, A.data(), s.K, Pb, nullptr, C.data(), s.N); }, 0.3);
    }
    std::printf("%-5s %-36s %10.1f %10.1f %7.2fx %10.1f %7.2fx\n", row.label, s.name,
                flop / t_gemm / 1e9, flop / t_pack / 1e9, t_gemm / t_pack, flop / t_bf16 / 1e9, t_pack / t_bf16);
  }
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench gemm", "GFLOP/s of the denoiser's GEMM shapes, ours beside PyTorch");
  bench::add_no_torch_option(opts);
  opts.add_options()("packed-only", "only the inference (packed) table");
  const auto args = cli::parse(opts, argc, argv,
                               {"[options]", {"dg-bench gemm --packed-only"}, "Timed at 1 and 2 threads (fixed)."});
  set_num_threads(2);
  const bool bf16 = bf16_supported();
  if (!bf16) std::printf("%s: the bf16 columns are empty\n", precision_fallback_note(Precision::BF16).c_str());
  packed_table(bf16);
  if (args.count("packed-only")) return 0;
  std::vector<GemmShape> shapes = {{"square 2048³ (peak reference)", false, false, 2048, 2048, 2048}};
  for (int64_t B : {1, 64})
    for (auto& s : model_shapes(B)) shapes.push_back(s);

  // The reference: torch.matmul on the same shapes, same machine, same run.
  std::string torch_out;
  if (!args.count("no-torch") && bench::torch_available()) {
    std::ostringstream spec;
    for (size_t i = 0; i < shapes.size(); ++i)
      spec << i << ":" << shapes[i].ta << ":" << shapes[i].tb << ":" << shapes[i].M << ":" << shapes[i].N << ":"
           << shapes[i].K << " ";
    torch_out = bench::run_reference("gemm.py", spec.str());
  }
  const bool have_torch = !torch_out.empty();
  std::printf("%-40s %10s %10s %10s %10s %8s %10s %10s %8s %9s %9s %8s\n", "shape", "ours 1t", "ours 2t", "torch 1t",
              "torch 2t", "2t ratio", "bf16 1t", "bf16 2t", "bf16/f32", "f32 cpu", "bf16 cpu", "bf16/f32");
  std::string keys;  // key=value lines after the table
  for (size_t i = 0; i < shapes.size(); ++i) {
    double g[2][2] = {{NAN, NAN}, {NAN, NAN}};  // [precision][threads − 1]
    double cpu[2] = {NAN, NAN};                  // [precision], 1 thread, per CPU second
    for (int p = 0; p < (bf16 ? 2 : 1); ++p)
      for (int nt : {1, 2}) {
        set_num_threads(nt);
        g[p][nt - 1] = gflops_of(shapes[i], p ? Precision::BF16 : Precision::Float32, nt == 1 ? &cpu[p] : nullptr);
      }
    const std::string id = "gflops_" + std::to_string(i);
    const double t1 = have_torch ? bench::parse_value(torch_out, id + "_t1") : NAN;
    const double t2 = have_torch ? bench::parse_value(torch_out, id + "_t2") : NAN;
    std::printf("%-40s %10.1f %10.1f %10.1f %10.1f %7.2fx %10.1f %10.1f %7.2fx %9.1f %9.1f %7.2fx\n",
                shapes[i].name.c_str(), g[0][0], g[0][1], t1, t2, g[0][1] / t2, g[1][0], g[1][1], g[1][1] / g[0][1],
                cpu[0], cpu[1], cpu[1] / cpu[0]);
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s_t1=%.1f\n%s_t2=%.1f\n%s_bf16_t1=%.1f\n%s_bf16_t2=%.1f\ntorch_%s_t1=%.1f\ntorch_%s_t2=%.1f\n"
                  "%s_t1_cpu=%.1f\n%s_bf16_t1_cpu=%.1f\n",
                  id.c_str(), g[0][0], id.c_str(), g[0][1], id.c_str(), g[1][0], id.c_str(), g[1][1], id.c_str(), t1,
                  id.c_str(), t2, id.c_str(), cpu[0], id.c_str(), cpu[1]);
    keys += line;
  }
  std::printf("(GFLOP/s; ratio = ours / torch at 2 threads; bf16/f32 = our bf16 / our float32 at 2 threads; cpu ="
              " 1 thread, per second of CPU time%s)\n",
              have_torch ? "" : "; PyTorch not available: install python3-torch for the reference");
  std::printf("%s", keys.c_str());
  return 0;
}

const dg::cli::Register reg("gemm", "GFLOP/s of the model's GEMM shapes at 1 and 2 threads vs PyTorch", run);
}  // namespace
