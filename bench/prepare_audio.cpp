// dg-bench audio: speed of the speech path of dg-prepare (resampling, loudness, the 81-d
// ZeroEGGS feature) on a synthetic signal, reported as seconds of audio per wall-clock second.
#include <cxxopts.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "cli.hpp"
#include "data/audio_io.hpp"
#include "data/loudness.hpp"
#include "data/speech_feature.hpp"
#include "tensor/rng.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

namespace {

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench audio", "speed of the speech feature pipeline");
  opts.add_options()
    ("minutes", "length of the test signal", cxxopts::value<double>()->default_value("10"));
  const auto args = dg::cli::parse(opts, argc, argv, {"[options]", {"dg-bench audio --minutes 10"}, ""});
  const double seconds = args["minutes"].as<double>() * 60.0;
  // A voiced-like signal at 44.1 kHz: harmonics with a syllable-rate envelope, plus noise.
  const int source_rate = 44100;
  std::vector<float> x(static_cast<size_t>(seconds * source_rate));
  uint32_t noise = 12345;
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / source_rate, env = 0.5 + 0.5 * std::sin(2 * M_PI * 4.0 * t);
    noise = noise * 1664525u + 1013904223u;
    x[i] = static_cast<float>(0.2 * env * (std::sin(2 * M_PI * 140 * t) + 0.5 * std::sin(2 * M_PI * 280 * t)) +
                              0.01 * (double(noise >> 8) / double(1 << 24) - 0.5));
  }
  std::printf("dg-bench audio: %.1f min of 44.1 kHz speech-like signal, %d threads\n", seconds / 60, dg::num_threads());

  const std::clock_t cpu0 = std::clock();
  auto t0 = std::chrono::steady_clock::now();
  std::vector<float> y = dg::resample(x, source_rate, 16000);
  const double t_resample = dg::seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  dg::normalize_loudness_ebur128(y, 16000, -23.0);
  const double t_ebur128 = dg::seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const double lufs = dg::bs1770_loudness_pyloudnorm(y, 16000);
  const double t_bs1770 = dg::seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const dg::FeatureMatrix f = dg::zeggs_speech_feature(y, 20, dg::frames_covered(y.size(), 16000, 20));
  const double t_feature = dg::seconds_since(t0);
  const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;

  auto line = [&](const char* what, double t) {
    std::printf("  %-34s %8.3f s   %8.0f x real time\n", what, t, seconds / t);
  };
  line("soxr HQ 44.1 -> 16 kHz", t_resample);
  line("libebur128 static gain", t_ebur128);
  line("BS.1770 (ZeroEGGS, -20 LUFS)", t_bs1770);
  line("81-d log-mel feature (incl. BS.1770)", t_feature);
  const double total = t_resample + t_ebur128 + t_feature;
  line("total speech path", total);
  std::printf("  (%lld frames, loudness %.2f LUFS; an hour of speech takes %.1f s wall, %.1f s CPU)\n",
              static_cast<long long>(f.rows()), lufs, total * 3600.0 / seconds, cpu * 3600.0 / seconds);
  return 0;
}

dg::cli::Register reg("audio", "speech feature pipeline speed (resample, loudness, log-mel)", run);

}  // namespace
