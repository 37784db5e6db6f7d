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
    ("samples", "samples per window", cxxopts::value<int64_t>()->default_value("70400"));
  dg::cli::add_threads_option(opts);
  const auto args = dg::cli::parse(opts, argc, argv, {"[options]", {"dg-bench wavlm --threads 2 --reps 3"}, ""});
  dg::cli::apply_threads_option(args);
  const int reps = std::max(1, args["reps"].as<int>());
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
  const auto m = dg::WavLM::load(model);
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
  const double load_before = load_average();
  m->extract_features(wav.data(), n);  // warm-up
  double best = INFINITY, best_cpu = INFINITY;
  dg::WavLMStageTimes stages;  // of the fastest run
  for (int r = 0; r < reps; ++r) {
    dg::WavLMStageTimes t;
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    m->extract_features(wav.data(), n, &t);
    const double wall = dg::seconds_since(t0);
    best_cpu = std::min(best_cpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
    std::printf("ours_run_%d_seconds=%.4f\n", r + 1, wall);
    if (wall < best) best = wall, stages = t;
  }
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
  std::printf("load_average_before=%.2f\nload_average_after=%.2f\n", load_before, load_average());
  std::printf("ratio_ours_over_torch=%.3f   (target <= 0.4)\nratio_cpu_ours_over_torch=%.3f\n", best / torch_s,
              best_cpu / torch_cpu);
  if (!args.count("model")) std::filesystem::remove(model);
  return 0;
}

dg::cli::Register reg("wavlm", "WavLM-Large per 4.4 s window, ours vs PyTorch (same weights)", run);

}  // namespace
