// dg-bench train: the trainer's end-to-end throughput (data order, batch gathering from the
// dataset, noising, condition masks, model step, AdamW) against the bare model step on a fixed,
// pre-built batch (forward, loss, backward, AdamW only). The difference is the trainer's cost.
//
//   dg-bench train [--config configs/quickstart.yaml] [--set k=v ...] [--steps 20]
//   mpirun -np N dg-bench train --mpi [--threads T] [--allreduce-mb 36]   (bench/train_mpi.cpp)
#include <cxxopts.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "bench_util.hpp"
#include "cli.hpp"
#include "config.hpp"
#include "run_options.hpp"
#include "diffusion/gaussian.hpp"
#include "diffusion/trainer.hpp"
#include "diffusion/window_sampler.hpp"
#include "tensor/threads.hpp"
#include "train/training_run.hpp"
#include "train_mpi.hpp"
#include "tensor/timing.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  const std::vector<std::string> sets = dg::cli::take_set_options(argc, argv);
  cxxopts::Options opts("dg-bench train", "trainer end-to-end samples/s vs the bare model step");
  opts.add_options()("config", "run configuration", cxxopts::value<std::string>()->default_value("configs/quickstart.yaml"))(
      "set", "override a configuration key (repeatable)")(
      "steps", "timed steps per mode (medians are reported)", cxxopts::value<int>()->default_value("20"))(
      "rounds", "multiplies --steps", cxxopts::value<int>()->default_value("1"))(
      "mpi", "under mpirun: the data-parallel step (compute / wait / allreduce) against one process")(
      "allreduce-mb", "with --mpi: also time the allreduce of a gradient of this many MB (DSG: 36)",
      cxxopts::value<double>()->default_value("36"))(
      "collective-timeout", "with --mpi: seconds before a rank gives up on the others",
      cxxopts::value<double>()->default_value("3600"));
  dg::cli::add_threads_option(opts, "", "0");  // per rank with --mpi
  const auto args = dg::cli::parse(opts, argc, argv, {"[options]", {"dg-bench train --config configs/quickstart.yaml --steps 20",
                                                                    "mpirun -np 2 dg-bench train --mpi --threads 1"}, ""});
  const dg::Config config = dg::load_config(args["config"].as<std::string>(), sets);
  dg::cli::apply_threads_option(args);
  const dg::TrainConfig& tc = config.train;
  const dg::DenoiserConfig mc = config.denoiser();
  const dg::WindowDataset data(config.data.dataset, "train", mc.styles, mc.n_poses, mc.has_text(),
                               dg::parse_data_loading(config.data.load),
                               dg::parse_audio_normalization(config.data.audio_normalization));

  // The run as dg-train makes it (train/training_run), seed 0.
  dg::TrainingRunOptions run_options = dg::training_run_options(config);
  run_options.seed = 0;
  if (args.count("mpi"))
    return dg::bench::train_mpi(config, run_options, data, args["steps"].as<int>() * args["rounds"].as<int>(),
                                args["allreduce-mb"].as<double>(), args["collective-timeout"].as<double>());
  dg::TrainingRun run_state(mc, run_options, data);
  std::cout << "train split: " << data.size() << " windows, " << data.clip_bytes() / 1048576 << " MiB of clips, "
            << (data.streaming() ? "streamed per batch" : "in memory") << " (data.load: " << config.data.load << ")\n";
  dg::Denoiser& model = run_state.model;
  dg::AdamW& optim = run_state.optim;

  // The bare step's inputs, built once, as the trainer builds them.
  const dg::TrainBatch fixed = data.batch(run_state.sampler.next_batch());
  dg::Generator g(4);
  const dg::DenoiserInput in = run_state.trainer.make_input(fixed, g, true);
  model.train();
  const auto bare_step = [&] {
    optim.zero_grad();
    dg::Var loss = dg::x0_loss(model.forward(in, g), fixed.motion);
    loss.backward();
    optim.step();
  };
  double data_seconds = 0;
  const auto trainer_step = [&] { data_seconds += run_state.step().data_seconds; };
  const int steps = args["steps"].as<int>(), rounds = args["rounds"].as<int>();
  // Wall time is what a user sees; process CPU time (all threads) is less sensitive to other
  // load. The two modes alternate step by step, so a change in load hits both alike.
  std::vector<double> bare_cpu, full_cpu;
  const auto time_one = [&](const std::function<void()>& fn, std::vector<double>& wall, std::vector<double>& cpu) {
    const double c0 = dg::process_cpu_seconds();
    const auto t0 = Clock::now();
    fn();
    wall.push_back(dg::seconds_since(t0));
    cpu.push_back(dg::process_cpu_seconds() - c0);
  };
  bare_step();  // warm-up: allocations, first-touch pages
  trainer_step();
  data_seconds = 0;
  std::vector<double> bare, full;
  for (int i = 0; i < steps * rounds; ++i) {
    time_one(bare_step, bare, bare_cpu);
    time_one(trainer_step, full, full_cpu);
  }
  const double B = static_cast<double>(tc.batch_size);
  const double bare_sps = B / median(bare), full_sps = B / median(full);
  const double data_share = data_seconds / (steps * rounds) / median(full);
  std::printf("model %lld parameters, batch %lld, %d threads, %lld train windows (%s)\n",
              static_cast<long long>(model.parameter_count()), static_cast<long long>(tc.batch_size), dg::num_threads(),
              static_cast<long long>(data.size()), config.data.dataset.c_str());
  std::printf("%-34s %10s %12s %14s\n", "", "ms/step", "samples/s", "CPU ms/step");
  std::printf("%-34s %10.1f %12.1f %14.1f\n", "bare model step (fixed batch)", 1e3 * median(bare), bare_sps,
              1e3 * median(bare_cpu));
  std::printf("%-34s %10.1f %12.1f %14.1f\n", "trainer end to end", 1e3 * median(full), full_sps,
              1e3 * median(full_cpu));
  std::printf("trainer overhead %.1f%% (data loading %.1f%% of a step)\n", 100.0 * (bare_sps / full_sps - 1.0),
              100.0 * data_share);
  std::printf("cpu overhead %.1f%%\n", 100.0 * (median(full_cpu) / median(bare_cpu) - 1.0));
  std::printf("train_samples_per_s=%.2f\nbare_samples_per_s=%.2f\noverhead_pct=%.2f\ncpu_overhead_pct=%.2f\n", full_sps,
              bare_sps, 100.0 * (bare_sps / full_sps - 1.0), 100.0 * (median(full_cpu) / median(bare_cpu) - 1.0));
  return 0;
}

const dg::cli::Register reg("train", "trainer end-to-end samples/s (data, masks) vs the bare model step", run);

}  // namespace
