// dg-bench wavlm: seconds per DSG window (70,400 samples, 4.4 s -> 219 frames) of WavLM-Large,
// ours beside PyTorch running the same weights in the same run (tests/reference/wavlm_ref.py).
// Without --model, PyTorch writes random Large weights (1.26 GB) to a temporary file first.
#include <cxxopts.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "bench_util.hpp"
#include "cli.hpp"
#include "nn/wavlm.hpp"
#include "tensor/bf16.hpp"
#include "tensor/npy.hpp"
#include "tensor/rng.hpp"
#include "tensor/storage.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench wavlm", "WavLM-Large per 4.4 s window, ours vs PyTorch");
  opts.add_options()
    ("model", "a WavLM .pt (default: random Large weights written by PyTorch)", cxxopts::value<std::string>())
    ("reps", "timed forwards per side (the minimum is reported)", cxxopts::value<int>()->default_value("3"))
    ("samples", "samples per window", cxxopts::value<int64_t>()->default_value("70400"))
    ("precision", "float32 | bf16 (bf16: also the bf16 model, timed after float32's, and its features' "
     "distance from float32's)", cxxopts::value<std::string>()->default_value("float32"));
  dg::cli::add_threads_option(opts);
  const auto args = dg::cli::parse(opts, argc, argv, {"[options]", {"dg-bench wavlm --threads 2 --reps 3", "dg-bench wavlm --precision bf16"}, ""});
  dg::cli::apply_threads_option(args);
  const int reps = std::max(1, args["reps"].as<int>());
  const dg::Precision precision = dg::parse_precision(args["precision"].as<std::string>(), "--precision");
  const std::string fallback = dg::precision_fallback_note(precision);
  if (!fallback.empty()) std::printf("%s\n", fallback.c_str());
  const int64_t n = args["samples"].as<int64_t>();
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "dg_bench_wavlm";
  std::filesystem::create_directories(tmp);
  std::string model = args.count("model") ? args["model"].as<std::string>() : (tmp / "WavLM-Large-random.pt").string();
  const std::string ref = std::string("../../tests/reference/wavlm_ref.py");
  if (!args.count("model")) {
    DG_CHECK(dg::bench::torch_available(), "no --model given and PyTorch is not available to write random weights");
    dg::bench::run_reference(ref, "make --config large --variant fileobj --out " + model);
    DG_CHECK(std::filesystem::exists(model), "PyTorch failed to write ", model);
  }
  dg::Generator g(7);
  std::vector<dg::real> wav(static_cast<size_t>(n));
  g.normal(wav.data(), n);
  for (auto& v : wav) v *= 0.1f;
  const std::string wav_path = (tmp / "window.npy").string();
  dg::write_npy(wav_path, dg::Shape{n}, std::vector<double>(wav.begin(), wav.end()));

  const auto t_load = std::chrono::steady_clock::now();
  auto m = dg::WavLM::load(model);
  const double load_s = dg::seconds_since(t_load);
  std::printf("dg-bench wavlm: %s (sha256 %s), %lld samples -> %lld frames, %d threads\n", model.c_str(),
              m->sha256().substr(0, 16).c_str(), static_cast<long long>(n),
              static_cast<long long>(m->config().frames_for(n)), dg::num_threads());
  // The machine may be shared: the load average beside the figures, CPU seconds beside wall.
  auto load_average = [] {
    double one = NAN;
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
      if (std::fscanf(f, "%lf", &one) != 1) one = NAN;
      std::fclose(f);
    }
    return one;
  };
  struct Timing {
    double best = INFINITY, best_cpu = INFINITY;
    dg::WavLMStageTimes stages;  // of the fastest run
    dg::Tensor features;         // (frames, D)
  };
  auto time_model = [&](const dg::WavLM& model_, const char* label) {
    Timing t;
    t.features = model_.extract_features(wav.data(), n);  // warm-up
    for (int r = 0; r < reps; ++r) {
      dg::WavLMStageTimes st;
      const std::clock_t c0 = std::clock();
      const auto t0 = std::chrono::steady_clock::now();
      model_.extract_features(wav.data(), n, &st);
      const double wall = dg::seconds_since(t0);
      t.best_cpu = std::min(t.best_cpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
      std::printf("%s_run_%d_seconds=%.4f\n", label, r + 1, wall);
      if (wall < t.best) t.best = wall, t.stages = st;
    }
    return t;
  };
  const double load_before = load_average();
  const Timing f32 = time_model(*m, "ours");
  const double best = f32.best, best_cpu = f32.best_cpu;
  const dg::WavLMStageTimes stages = f32.stages;
  const double rss = dg::bench::peak_rss_mib();
  const std::string out = dg::bench::run_reference(
      ref, "run --model " + model + " --wav " + wav_path + " --threads " + std::to_string(dg::num_threads()) +
               " --repeat " + std::to_string(reps + 1));
  const double torch_s = dg::bench::parse_value(out, "seconds"), torch_cpu = dg::bench::parse_value(out, "cpu_seconds");
  std::printf("load_seconds=%.2f\nweights_mib=%.1f\npeak_rss_mib=%.1f\n", load_s, double(m->weight_bytes()) / (1 << 20), rss);
  std::printf("ours_front_end_seconds=%.4f\nours_position_conv_seconds=%.4f\nours_attention_seconds=%.4f\n"
              "ours_ffn_seconds=%.4f\n",
              stages.front_end, stages.position_conv, stages.attention, stages.ffn);
  std::printf("ours_seconds_per_window=%.4f\nours_cpu_seconds_per_window=%.4f\ntorch_seconds_per_window=%.4f\n"
              "torch_cpu_seconds_per_window=%.4f\n",
              best, best_cpu, torch_s, torch_cpu);
  std::printf("ratio_ours_over_torch=%.3f   (target <= 0.4)\nratio_cpu_ours_over_torch=%.3f\n", best / torch_s,
              best_cpu / torch_cpu);
  if (precision == dg::Precision::BF16 && fallback.empty()) {
    // After PyTorch's run, so that both float32 figures come from the same minutes.
    m.reset();
    const auto m16 = dg::WavLM::load(model, dg::Precision::BF16);
    const Timing b16 = time_model(*m16, "ours_bf16");
    double d2 = 0, n2 = 0, worst = 0;
    for (int64_t i = 0; i < f32.features.numel(); ++i) {
      const double d = double(b16.features[i]) - f32.features[i];
      d2 += d * d, n2 += double(f32.features[i]) * f32.features[i], worst = std::max(worst, std::abs(d));
    }
    std::printf("weights_mib_bf16=%.1f\nours_bf16_front_end_seconds=%.4f\nours_bf16_position_conv_seconds=%.4f\n"
                "ours_bf16_attention_seconds=%.4f\nours_bf16_ffn_seconds=%.4f\n",
                double(m16->weight_bytes()) / (1 << 20), b16.stages.front_end, b16.stages.position_conv,
                b16.stages.attention, b16.stages.ffn);
    std::printf("ours_bf16_seconds_per_window=%.4f\nours_bf16_cpu_seconds_per_window=%.4f\n", b16.best, b16.best_cpu);
    std::printf("bf16_features_relative_rms_vs_float32=%.5f\nbf16_features_max_abs_vs_float32=%.4f\n",
                std::sqrt(d2 / n2), worst);
    std::printf("ratio_bf16_over_float32=%.3f\nratio_bf16_ours_over_torch=%.3f   (target <= 0.4)\n"
                "ratio_cpu_bf16_ours_over_torch=%.3f\n",
                b16.best / best, b16.best / torch_s, b16.best_cpu / torch_cpu);
  }
  std::printf("load_average_before=%.2f\nload_average_after=%.2f\n", load_before, load_average());
  if (!args.count("model")) std::filesystem::remove(model);
  return 0;
}

dg::cli::Register reg("wavlm", "WavLM-Large per 4.4 s window, ours vs PyTorch (same weights)", run);

}  // namespace
