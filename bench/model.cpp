// dg-bench model: the full DSG denoiser (SPEC §1) on 2 threads, ours beside PyTorch 1.13.
//
// Training samples/s at batch 64 (forward, loss, backward, AdamW, dropout and condition
// masking on), eval forward latency at batch 1 and 2, and peak RSS; the same measurements of
// tests/reference/denoiser_ref.py in a separate process (bench/reference/model.py), and ratios.
// --precision bf16 adds the training step with bf16 products (autograd/autocast.hpp: float32
// master weights, AdamW and everything but the Linear products) and the eval forward with the
// Linear weights packed in bf16 (the VDPBF16PS kernel, tensor/gemm_bf16.hpp), timed in rounds
// alternating with float32 so that both see the same load, the packs' sizes, and each
// precision's training peak RSS measured in a process of its own (--memory-probe).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cxxopts.hpp>
#include <string>

#include "autograd/autocast.hpp"
#include "autograd/ops.hpp"
#include "bench_util.hpp"
#include "cli.hpp"
#include "diffusion/condition_masks.hpp"
#include "diffusion/gaussian.hpp"
#include "diffusion/trainer.hpp"
#include "nn/adamw.hpp"
#include "nn/denoiser.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {
using namespace dg;

DenoiserInput make_input(const DenoiserConfig& c, int64_t B, uint64_t seed) {
  Generator g(seed);
  DenoiserInput in;
  in.x_t = Tensor::empty(Shape{B, c.n_poses, c.motion_dim});  // (B, M, D)
  g.normal(in.x_t.data(), in.x_t.numel());
  for (int64_t b = 0; b < B; ++b) in.t.push_back(static_cast<int64_t>(g.next_below(1000)));
  in.style = Tensor::zeros(Shape{B, c.style_dim()});  // (B, 6)
  for (int64_t b = 0; b < B; ++b) in.style[b * c.style_dim() + b % c.style_dim()] = 1;
  in.seed = Tensor::empty(Shape{B, c.n_seed, c.motion_dim});  // (B, N, D)
  g.normal(in.seed.data(), in.seed.numel());
  in.audio = Tensor::empty(Shape{B, c.n_poses, c.audio_dim});  // (B, M, A)
  g.normal(in.audio.data(), in.audio.numel());
  return in;
}

// Median wall seconds per call after a warm-up; *cpu receives the mean process CPU seconds
// per call (all threads), which a busy machine distorts far less than wall time.
double median_seconds(const std::function<void()>& fn, int reps, double* cpu = nullptr) {
  using clock = std::chrono::steady_clock;
  fn();
  std::vector<double> t;
  const double c0 = process_cpu_seconds();
  for (int r = 0; r < reps; ++r) {
    const auto s = clock::now();
    fn();
    t.push_back(std::chrono::duration<double>(clock::now() - s).count());
  }
  if (cpu) *cpu = (process_cpu_seconds() - c0) / reps;
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench model", "the full DSG denoiser: training and inference speed, memory, vs PyTorch");
  opts.add_options()("batch", "training batch", cxxopts::value<int64_t>()->default_value("64"))(
      "steps", "timed training steps (median)", cxxopts::value<int>()->default_value("3"))(
      "precision", "float32 | bf16 (bf16: also the bf16 eval forward, beside float32)",
      cxxopts::value<std::string>()->default_value("float32"))(
      "memory-probe", "run only the training steps in this precision (float32 | bf16) and print their peak RSS "
      "(--precision bf16 runs one per precision, each in its own process)", cxxopts::value<std::string>());
  cli::add_threads_option(opts, "", "2");
  bench::add_no_torch_option(opts);
  const auto args = cli::parse(opts, argc, argv, {"[options]", {"dg-bench model --threads 2", "dg-bench model --precision bf16"}, ""});
  cli::apply_threads_option(args);
  const int threads = num_threads();
  const int64_t B = args["batch"].as<int64_t>();
  const int steps = args["steps"].as<int>();
  const Precision precision = parse_precision(args["precision"].as<std::string>(), "--precision");

  const DenoiserConfig config;  // SPEC §1: the published DSG model
  Generator init(0), gen(1);
  Denoiser model(config, init);
  AdamWOptions o;
  o.lr = 3e-5;
  o.weight_decay = 0;
  AdamW opt(model.named_parameters(), o);
  DenoiserInput train_in = make_input(config, B, 2);
  // Condition dropout as the trainer draws it (diffusion/condition_masks), at its default rates.
  const TrainerOptions rates;
  Generator mask_gen(4);
  const ConditionMasks masks = sample_condition_masks(B, rates.p_drop_style, rates.p_drop_seed, mask_gen);
  train_in.style_keep = masks.style_keep;
  train_in.seed_keep = masks.seed_keep;
  Tensor target = Tensor::empty(Shape{B, config.n_poses, config.motion_dim});  // (B, M, D)
  gen.normal(target.data(), target.numel());

  model.train();
  const bool bf16 = precision == Precision::BF16 && bf16_supported();
  auto train_step = [&] {
    opt.zero_grad();
    Var loss = x0_loss(model.forward(train_in, gen), target);
    loss.backward();
    opt.step();
  };
  // A probe process: the training steps alone, one precision, and the peak RSS they reach. In
  // one process the second precision's peak would build on the allocator's state after the
  // first's (the block cache keeps freed buffers of the sizes the first asked for).
  if (args.count("memory-probe")) {
    AutocastGuard autocast(parse_precision(args["memory-probe"].as<std::string>(), "--memory-probe"));
    for (int s = 0; s <= steps; ++s) train_step();
    std::printf("probe_peak_rss_mb=%.1f\n", bench::peak_rss_mib());
    return 0;
  }
  double probe_rss[2] = {NAN, NAN};  // [float32, bf16]: each training's peak RSS in its own process
  if (bf16)
    for (int p = 0; p < 2; ++p)
      probe_rss[p] = bench::parse_value(
          bench::run_self("model --memory-probe " + std::string(p ? "bf16" : "float32") + " --batch " +
                          std::to_string(B) + " --steps " + std::to_string(steps) + " --threads " +
                          std::to_string(threads)),
          "probe_peak_rss_mb");

  double step_cpu = 0;
  const double step = median_seconds(train_step, steps, &step_cpu);
  const double train_sps = B / step;
  // Mixed precision (autograd/autocast.hpp): the Linear products in bf16, the rest float32.
  double step_cpu_bf16 = NAN, step_bf16 = NAN;
  if (bf16) {
    AutocastGuard autocast(Precision::BF16);
    step_bf16 = median_seconds(train_step, steps, &step_cpu_bf16);
  }

  // The eval forward as the sampler runs it: weights packed once for the inference GEMM. With
  // bf16, rounds alternate float32 and bf16 packs and each figure is the median of its rounds.
  model.eval();
  const int64_t pack_bytes = model.pack_weights();
  const int rounds = bf16 ? 3 : 1;
  double fwd_ms[2][3] = {}, fwd_cpu_ms[2][3] = {};  // [float32, bf16][batch]
  int64_t pack_bytes_bf16 = 0;
  for (int64_t b : {1, 2}) {
    const DenoiserInput in = make_input(config, b, 3);
    NoGradGuard ng;
    std::vector<double> wall[2], cpu_ms[2];
    for (int r = 0; r < rounds; ++r)
      for (int p = 0; p < (bf16 ? 2 : 1); ++p) {
        const int64_t bytes = model.pack_weights(p ? Precision::BF16 : Precision::Float32);
        if (p) pack_bytes_bf16 = bytes;
        double cpu = 0;
        wall[p].push_back(1e3 * median_seconds([&] { model.forward(in, gen); }, 30, &cpu));
        cpu_ms[p].push_back(1e3 * cpu);
      }
    for (int p = 0; p < (bf16 ? 2 : 1); ++p) {
      std::sort(wall[p].begin(), wall[p].end());
      std::sort(cpu_ms[p].begin(), cpu_ms[p].end());
      fwd_ms[p][b] = wall[p][wall[p].size() / 2];
      fwd_cpu_ms[p][b] = cpu_ms[p][cpu_ms[p].size() / 2];
    }
  }
  model.pack_weights();  // float32 again for the encoder figures below
  const double rss = bench::peak_rss_mib();

  // The encoder layer's copies at the model's shapes (L = M + 1 tokens): what each fused form
  // saves over the one below it. Process CPU ms per call (all threads), the load-robust measure.
  //   training (batch B, forward + backward): composed from primitives vs the fused layer
  //   eval (batch 1, no graph, packed weights): the fused layer, layer by layer, vs the
  //   single-parallel-region inference kernel (encoder_forward takes it)
  const int64_t L = config.n_poses + 1, C = config.latent_dim;
  auto encoder_cpu_ms = [&](int64_t batch, bool training, int reps, const std::function<Var(const Var&)>& stack) {
    Tensor x = Tensor::empty(Shape{batch, L, C});  // (B, L, C)
    Generator gx(5);
    gx.normal(x.data(), x.numel());
    model.train(training);
    double cpu = 0;
    median_seconds(
        [&] {
          if (!training) {
            NoGradGuard ng;
            stack(Var(x));
            return;
          }
          Var in(x, true);
          sum(stack(in)).backward();
        },
        reps, &cpu);
    model.eval();
    return 1e3 * cpu;
  };
  const auto composed = [&](const Var& x) {
    Var s = x;
    for (const auto& layer : model.layers) s = layer->forward_composed(s, gen);
    return s;
  };
  const auto fused = [&](const Var& x) {
    Var s = x;
    for (const auto& layer : model.layers) s = layer->forward(s, gen);
    return s;
  };
  const auto kernel = [&](const Var& x) { return encoder_forward(model.layers, x, gen); };
  const double enc_train_composed = encoder_cpu_ms(B, true, steps, composed);
  const double enc_train_fused = encoder_cpu_ms(B, true, steps, fused);
  const double enc_eval_composed = encoder_cpu_ms(1, false, 30, composed);
  const double enc_eval_fused = encoder_cpu_ms(1, false, 30, fused);
  const double enc_eval_kernel = encoder_cpu_ms(1, false, 30, kernel);

  std::string ref;
  if (!args.count("no-torch") && bench::torch_available())
    ref = bench::run_reference("model.py", "--batch " + std::to_string(B) + " --steps " + std::to_string(steps) +
                                               " --threads " + std::to_string(threads));
  const bool have = !ref.empty();
  const double t_sps = have ? bench::parse_value(ref, "train_samples_per_s") : NAN;
  const double t_b1 = have ? bench::parse_value(ref, "forward_ms_b1") : NAN;
  const double t_b2 = have ? bench::parse_value(ref, "forward_ms_b2") : NAN;
  const double t_rss = have ? bench::parse_value(ref, "peak_rss_mb") : NAN;
  const double t_step_cpu = have ? bench::parse_value(ref, "train_cpu_s_per_step") : NAN;
  const double t_b1_cpu = have ? bench::parse_value(ref, "forward_cpu_ms_b1") : NAN;

  std::printf("DSG denoiser (%lld parameters), %d threads\n", static_cast<long long>(model.parameter_count()), threads);
  std::printf("%-36s %12s %12s %10s  %s\n", "measure", "ours", "torch", "ratio", "target");
  std::printf("%-36s %12.2f %12.2f %9.2fx  >= 1.5x\n", ("training samples/s (batch " + std::to_string(B) + ")").c_str(),
              train_sps, t_sps, train_sps / t_sps);
  std::printf("%-36s %12.2f %12.2f %9.2fx  <= 0.6x\n", "eval forward, batch 1 (ms)", fwd_ms[0][1], t_b1, fwd_ms[0][1] / t_b1);
  std::printf("%-36s %12.2f %12.2f %9.2fx\n", "eval forward, batch 2 (ms)", fwd_ms[0][2], t_b2, fwd_ms[0][2] / t_b2);
  std::printf("%-36s %12.1f %12.1f %9.2fx  <= 0.5x\n", "peak RSS (MiB)", rss, t_rss, rss / t_rss);
  std::printf("%-36s %12.3f %12.3f %9.2fx\n", "training CPU s per step (all threads)", step_cpu, t_step_cpu,
              step_cpu / t_step_cpu);
  std::printf("%-36s %12.2f %12.2f %9.2fx\n", "forward batch 1 CPU ms (all threads)", fwd_cpu_ms[0][1], t_b1_cpu,
              fwd_cpu_ms[0][1] / t_b1_cpu);
  std::printf("(CPU time is the load-robust measure when other processes share the cores)\n");
  std::printf("encoder stack (%lld layers), CPU ms per call: training batch %lld: composed %.1f, fused %.1f (%.2fx); "
              "eval batch 1: composed %.2f, fused %.2f, inference kernel %.2f (%.2fx over fused)\n",
              static_cast<long long>(config.layers), static_cast<long long>(B), enc_train_composed, enc_train_fused,
              enc_train_composed / enc_train_fused, enc_eval_composed, enc_eval_fused, enc_eval_kernel,
              enc_eval_fused / enc_eval_kernel);
  if (precision == Precision::BF16 && !bf16)
    std::printf("%s: no bf16 figures\n", precision_fallback_note(Precision::BF16).c_str());
  if (bf16)
    std::printf("%-36s %12.2f %12s %9.2fx  >= 1.5x\n%-36s %12.3f %12s %9.2fx\n",
                ("training bf16 samples/s (batch " + std::to_string(B) + ")").c_str(), B / step_bf16, "(/ f32)",
                step / step_bf16, "training bf16 CPU s per step", step_cpu_bf16, "(/ f32)", step_cpu_bf16 / step_cpu);
  if (bf16)
    std::printf("%-36s %12.1f %12.1f %9.2fx  <= 1.0x (bf16 / f32; each precision's training in its own process)\n",
                "training peak RSS f32, bf16 (MiB)", probe_rss[0], probe_rss[1], probe_rss[1] / probe_rss[0]);
  if (bf16)
    std::printf("%-36s %12.2f %12s %9.2fx  <= 0.65x\n%-36s %12.2f %12s %9.2fx\n%-36s %12.2f %12s %9.2fx\n",
                "eval forward bf16, batch 1 (ms)", fwd_ms[1][1], "(/ f32)", fwd_ms[1][1] / fwd_ms[0][1],
                "eval forward bf16, batch 2 (ms)", fwd_ms[1][2], "(/ f32)", fwd_ms[1][2] / fwd_ms[0][2],
                "forward bf16 batch 1 CPU ms", fwd_cpu_ms[1][1], "(/ f32)", fwd_cpu_ms[1][1] / fwd_cpu_ms[0][1]);
  if (!have) std::printf("(PyTorch reference not run: %s)\n", args.count("no-torch") ? "--no-torch" : "python3-torch not importable");
  std::printf("train_samples_per_s=%.3f\nforward_ms_b1=%.3f\nforward_ms_b2=%.3f\npeak_rss_mb=%.1f\n", train_sps, fwd_ms[0][1],
              fwd_ms[0][2], rss);
  std::printf("train_cpu_s_per_step=%.3f\nforward_cpu_ms_b1=%.3f\n", step_cpu, fwd_cpu_ms[0][1]);
  std::printf("weight_pack_mb=%.2f\n", pack_bytes / 1048576.0);
  if (bf16)
    std::printf("forward_ms_b1_bf16=%.3f\nforward_ms_b2_bf16=%.3f\nforward_cpu_ms_b1_bf16=%.3f\nforward_cpu_ms_b2_bf16=%.3f\n"
                "forward_cpu_ms_b2=%.3f\nforward_bf16_over_f32_b1=%.3f\nforward_bf16_over_f32_b2=%.3f\n"
                "forward_cpu_bf16_over_f32_b1=%.3f\nweight_pack_mb_bf16=%.2f\ntrain_samples_per_s_bf16=%.3f\n"
                "train_cpu_s_per_step_bf16=%.3f\ntrain_bf16_over_f32=%.3f\n",
                fwd_ms[1][1], fwd_ms[1][2], fwd_cpu_ms[1][1], fwd_cpu_ms[1][2], fwd_cpu_ms[0][2],
                fwd_ms[1][1] / fwd_ms[0][1], fwd_ms[1][2] / fwd_ms[0][2], fwd_cpu_ms[1][1] / fwd_cpu_ms[0][1],
                pack_bytes_bf16 / 1048576.0, B / step_bf16, step_cpu_bf16, step / step_bf16);
  if (bf16)
    std::printf("train_peak_rss_mb=%.1f\ntrain_peak_rss_mb_bf16=%.1f\ntrain_peak_rss_bf16_over_f32=%.3f\n", probe_rss[0],
                probe_rss[1], probe_rss[1] / probe_rss[0]);
  std::printf("encoder_train_cpu_ms_composed=%.2f\nencoder_train_cpu_ms_fused=%.2f\nencoder_eval_cpu_ms_composed=%.3f\n"
              "encoder_eval_cpu_ms_fused=%.3f\nencoder_eval_cpu_ms_kernel=%.3f\n",
              enc_train_composed, enc_train_fused, enc_eval_composed, enc_eval_fused, enc_eval_kernel);
  if (have)
    std::printf("torch_train_samples_per_s=%.3f\ntorch_forward_ms_b1=%.3f\ntorch_forward_ms_b2=%.3f\ntorch_peak_rss_mb=%.1f\n"
                "torch_train_cpu_s_per_step=%.3f\ntorch_forward_cpu_ms_b1=%.3f\n",
                t_sps, t_b1, t_b2, t_rss, t_step_cpu, t_b1_cpu);
  return 0;
}

const dg::cli::Register reg("model", "the full DSG denoiser: training samples/s, forward latency, RSS vs PyTorch", run);
}  // namespace
