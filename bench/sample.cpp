// dg-bench sample: seconds of compute per second of motion for whole-file sampling with the
// full-size DSG denoiser (SPEC §1 sizes, random weights: speed does not depend on the values),
// 1000-step ancestral DDPM and 50-step DDIM, beside the PyTorch estimate from its batch-1 forward.
//
// One clip yields M − N = 80 new frames (4 s at 20 fps), so a sampler of S steps costs S
// forwards per 4 s of motion; the timed runs go through sample_sequence exactly as dg-sample does.
// --precision bf16 runs every measurement also with the weights packed in bf16 (dg-sample
// --precision bf16), float32 and bf16 one after the other, and prints key=value lines of both.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cxxopts.hpp>

#include "bench_util.hpp"
#include "cli.hpp"
#include "diffusion/sequence_sampler.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {
using namespace dg;

struct Timed {
  double compute_s, motion_s;
  double rtf() const { return compute_s / motion_s; }  // seconds of compute per second of motion
};

Timed time_sequence(const Denoiser& model, const NoiseSchedule& base, SequenceOptions opts, double motion_seconds) {
  const DenoiserConfig& c = model.config();
  const int64_t frames = static_cast<int64_t>(std::llround(motion_seconds * 20));
  Generator g(7);
  SequenceCondition cond;
  cond.audio = Tensor::empty(Shape{frames, c.audio_dim}, "audio");  // (F, A)
  g.normal(cond.audio.data(), cond.audio.numel());
  cond.style = Tensor::zeros(Shape{c.style_dim()}, "style");
  cond.style[0] = 1;
  const auto t0 = std::chrono::steady_clock::now();
  sample_sequence(model, base, cond, frames, opts, g);
  return {seconds_since(t0), frames / 20.0};
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench sample", "whole-file sampling speed of the full-size denoiser");
  cli::add_threads_option(opts, "", "2");
  opts.add_options()(
      "ddpm-seconds", "motion length for the 1000-step DDPM run", cxxopts::value<double>()->default_value("4"))(
      "ddim-seconds", "motion length for the 50-step DDIM runs", cxxopts::value<double>()->default_value("20"))(
      "forward-only", "time the forward only")(
      "precision", "float32 | bf16 (bf16: every figure also in bf16, beside float32)",
      cxxopts::value<std::string>()->default_value("float32"));
  bench::add_no_torch_option(opts);
  const auto args = cli::parse(opts, argc, argv, {"[options]", {"dg-bench sample --threads 2", "dg-bench sample --precision bf16"}, ""});
  cli::apply_threads_option(args);
  const int threads = num_threads();
  const Precision precision = parse_precision(args["precision"].as<std::string>(), "--precision");
  const bool bf16 = precision == Precision::BF16 && bf16_supported();
  if (precision == Precision::BF16 && !bf16) std::printf("%s\n", precision_fallback_note(precision).c_str());
  std::vector<Precision> precisions{Precision::Float32};
  if (bf16) precisions.push_back(Precision::BF16);
  Generator init(1);
  DenoiserConfig cfg;  // the published DSG sizes, WavLM input, no text
  Denoiser model(cfg, init);
  model.eval();
  const NoiseSchedule base = cosine_schedule(1000);

  // One eval forward at batch 1 and 2 (the two-pass modes), as the sampler calls it.
  double fwd_ms[2][2] = {{NAN, NAN}, {NAN, NAN}};  // [float32, bf16][batch − 1]
  for (int b = 1; b <= 2; ++b)
    for (Precision p : precisions) {
    ClipCondition c;
    c.style = Tensor::zeros(Shape{cfg.style_dim()});
    c.style[0] = 1;
    c.seed = Tensor::zeros(Shape{cfg.n_seed, cfg.motion_dim});
    c.audio = Tensor::empty(Shape{cfg.n_poses, cfg.audio_dim});
    init.normal(c.audio.data(), c.audio.numel());
    GuidanceOptions g;
    g.mode = b == 1 ? TwoPass::None : TwoPass::Guidance;
    g.gamma = 1.5;
    GuidedDenoiser pred(model, c, g, p);
    Tensor x = Tensor::empty(Shape{1, cfg.n_poses, cfg.motion_dim});
    init.normal(x.data(), x.numel());
    fwd_ms[p == Precision::BF16][b - 1] = 1000 * bench::time_per_call([&] { pred(x, 500); }, 1.0);
  }
  std::printf("dg-bench sample: full DSG denoiser (%lld parameters), %d threads\n",
              static_cast<long long>(model.parameter_count()), threads);
  std::printf("  eval forward: batch 1 %.2f ms, batch 2 %.2f ms (guidance / interpolation)\n", fwd_ms[0][0], fwd_ms[0][1]);
  if (bf16)
    std::printf("  eval forward bf16: batch 1 %.2f ms (%.2fx float32), batch 2 %.2f ms (%.2fx)\n", fwd_ms[1][0],
                fwd_ms[1][0] / fwd_ms[0][0], fwd_ms[1][1], fwd_ms[1][1] / fwd_ms[0][1]);
  std::string keys;  // key=value lines, printed at the end
  auto key = [&](const std::string& name, double value) {
    keys += name + "=" + std::to_string(value) + "\n";
  };
  key("forward_ms_b1", fwd_ms[0][0]);
  key("forward_ms_b2", fwd_ms[0][1]);
  if (bf16) {
    key("forward_ms_b1_bf16", fwd_ms[1][0]);
    key("forward_ms_b2_bf16", fwd_ms[1][1]);
  }

  double torch_ms = NAN, torch_ms2 = NAN;
  if (!args.count("no-torch")) {
    const std::string out = bench::run_reference("sample_forward.py", std::to_string(threads));
    torch_ms = bench::parse_value(out, "forward_b1_ms");
    torch_ms2 = bench::parse_value(out, "forward_b2_ms");
    if (std::isnan(torch_ms)) std::printf("  PyTorch reference unavailable (/usr/bin/python3 without torch?)\n");
    else std::printf("  PyTorch eval forward: batch 1 %.2f ms, batch 2 %.2f ms (same run)\n", torch_ms, torch_ms2);
  }
  if (args.count("forward-only")) {
    std::printf("%s", keys.c_str());
    return 0;
  }
  std::fflush(stdout);
  const double per_clip_motion = (cfg.n_poses - cfg.n_seed) / 20.0;  // 4 s of new motion per clip

  struct Case {
    const char* name;
    const char* id;  // of the key=value lines
    SamplerKind kind;
    int64_t steps;
    TwoPass pass;
    double seconds;
  };
  const Case cases[] = {
      {"DDPM 1000 steps", "ddpm1000", SamplerKind::Ddpm, 1000, TwoPass::None, args["ddpm-seconds"].as<double>()},
      {"DDIM   50 steps", "ddim50", SamplerKind::Ddim, 50, TwoPass::None, args["ddim-seconds"].as<double>()},
      {"DDIM   50 steps, guidance", "ddim50_guidance", SamplerKind::Ddim, 50, TwoPass::Guidance,
       args["ddim-seconds"].as<double>()}};
  std::printf("  %-27s %9s %9s %9s %12s %14s\n", "sampler", "precision", "motion s", "compute s", "s per s",
              "PyTorch est.");
  for (const Case& k : cases)
    for (Precision p : precisions) {
    SequenceOptions so;
    so.precision = p;
    so.sampler.kind = k.kind;
    so.sampler.steps = k.steps;
    so.guidance.mode = k.pass;
    so.guidance.gamma = 1.5;
    if (k.pass != TwoPass::None) {
      so.guidance.style2 = Tensor::zeros(Shape{cfg.style_dim()});
    }
    const Timed t = time_sequence(model, base, so, k.seconds);
    const double ref_ms = k.pass == TwoPass::None ? torch_ms : torch_ms2;
    const double torch_rtf = ref_ms * 1e-3 * k.steps / per_clip_motion;  // forwards only
    std::printf("  %-27s %9s %9.1f %9.2f %12.3f %14s\n", k.name, precision_name(p), t.motion_s, t.compute_s, t.rtf(),
                std::isnan(torch_rtf) ? "-" : (std::to_string(torch_rtf).substr(0, 6)).c_str());
    std::fflush(stdout);
    key(std::string(k.id) + "_s_per_s" + (p == Precision::BF16 ? "_bf16" : ""), t.rtf());
  }
  std::printf("  targets: 50-step DDIM <= 0.100 s per s (10x faster than real time); 1000-step DDPM <= 2.000;"
              " bf16 50-step DDIM <= 0.040\n");
  std::printf("%s", keys.c_str());
  return 0;
}

cli::Register reg("sample", "whole-file sampling speed: 1000-step DDPM and 50-step DDIM, beside PyTorch", run);
}  // namespace
