// dg-bench train --mpi, under `mpirun -np N`: the data-parallel step (train/distributed.hpp)
// split into compute (data, forward, backward, AdamW), waiting for the slowest rank and the
// gradient allreduce; against one process stepping the same global batch alone, with one
// rank's threads (the scaling efficiency) and with all the ranks' threads (the same cores); and
// the allreduce of an --allreduce-mb gradient (the full DSG model's is 36 MB).
#include "train_mpi.hpp"

#include <algorithm>
#include <cstdio>

#include "mpi/world.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"
#include "train/training_run.hpp"

namespace dg::bench {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct StepTimes {
  double wall = 0, cpu = 0;  // median seconds per step: wall clock, this process's CPU (all threads)
};

// `steps` single-process steps at `threads` threads.
StepTimes one_process_step(const DenoiserConfig& mc, const TrainingRunOptions& o, const WindowDataset& data, int steps,
                           int threads) {
  const int before = num_threads();
  set_num_threads(threads);
  TrainingRun run(mc, o, data);
  run.step();  // warm-up
  std::vector<double> t, cpu;
  for (int i = 0; i < steps; ++i) {
    const double c0 = process_cpu_seconds();
    const TrainStep s = run.step();
    cpu.push_back(process_cpu_seconds() - c0);
    t.push_back(s.data_seconds + s.step_seconds);
  }
  set_num_threads(before);
  return {median(t), median(cpu)};
}

}  // namespace

int train_mpi(const Config& config, const TrainingRunOptions& options, const WindowDataset& data, int steps,
              double allreduce_mb, double timeout_seconds) {
  const std::unique_ptr<Communicator> ranks = join_world(timeout_seconds);
  const int N = ranks->size(), T = num_threads();
  const bool root = ranks->rank() == 0;
  const DenoiserConfig mc = config.denoiser();
  const double B = static_cast<double>(options.batch_size);

  // ---- N ranks: the same run as `mpirun -np N dg-train` ----
  TrainingRun run(mc, options, data, ranks.get());
  run.step();  // warm-up
  std::vector<double> step, compute, wait, reduce, cpu, overlapped;  // per step, rank 0's (seconds)
  for (int i = 0; i < steps; ++i) {
    const double c0 = process_cpu_seconds();
    const TrainStep s = run.step();
    cpu.push_back(process_cpu_seconds() - c0);
    step.push_back(s.data_seconds + s.step_seconds);
    overlapped.push_back(s.overlapped);
    compute.push_back(step.back() - s.exchange_seconds);
    // After the backward pass a rank first waits for the slowest one (the longest compute), then
    // for the part of the allreduce the backward pass did not hide.
    std::vector<double> computes(static_cast<size_t>(N), 0.0);  // (ranks,) this step's compute
    computes[static_cast<size_t>(ranks->rank())] = compute.back();
    ranks->sum(computes.data(), N);
    wait.push_back(*std::max_element(computes.begin(), computes.end()) - compute.back());
    reduce.push_back(std::max(0.0, s.exchange_seconds - wait.back()));
  }
  int64_t parameters = 0;
  for (const AdamW::Slot& s : run.optim.slots()) parameters += s.param.value().numel();

  // ---- the allreduce alone, of a gradient of allreduce_mb MB in GradientSum's buckets ----
  const int64_t n = static_cast<int64_t>(allreduce_mb * 1e6 / sizeof(float));
  std::vector<float> gradient(static_cast<size_t>(n), 1.0f);  // (n,)
  std::vector<float*> buffers;
  std::vector<int64_t> sizes;
  constexpr int64_t kBucket = (int64_t{8} << 20) / static_cast<int64_t>(sizeof(float));
  for (int64_t b = 0; b < n; b += kBucket) {
    buffers.push_back(gradient.data() + b);
    sizes.push_back(std::min(kBucket, n - b));
  }
  std::vector<double> allreduce;
  for (int i = 0; i < 6; ++i) {
    ranks->barrier();  // time the transfer, not the arrival
    const auto t0 = std::chrono::steady_clock::now();
    ranks->sum(buffers, sizes);
    if (i > 0) allreduce.push_back(seconds_since(t0));  // the first one sets up the connections
  }

  // ---- one process alone on the same global batch (the other ranks wait, asleep) ----
  StepTimes one_rank_times, one_process_times;
  if (root) {
    one_rank_times = one_process_step(mc, options, data, steps, T);
    one_process_times = N == 1 ? one_rank_times : one_process_step(mc, options, data, steps, N * T);
  }
  const double one_rank = one_rank_times.wall, one_process = one_process_times.wall;
  ranks->barrier();
  if (!root) return 0;

  const double mpi_step = median(step);
  std::printf("%d ranks x %d threads, batch %lld (shares of %lld), %lld parameters (%.1f MB of gradient), %s\n", N, T,
              static_cast<long long>(options.batch_size), static_cast<long long>(batch_share(options.batch_size, 0, N).count),
              static_cast<long long>(parameters), 4e-6 * static_cast<double>(parameters), config.data.dataset.c_str());
  std::printf("%-44s %10s %12s\n", "", "ms/step", "samples/s");
  std::printf("%-44s %10.1f %12.1f\n", "N ranks (compute + wait + allreduce)", 1e3 * mpi_step, B / mpi_step);
  std::printf("%-44s %10.1f\n", "  compute (data, forward, backward, AdamW)", 1e3 * median(compute));
  std::printf("%-44s %10.1f\n", "  waiting for the slowest rank", 1e3 * median(wait));
  std::printf("%-44s %10.1f   (%.0f%% of the gradient started during the backward pass)\n",
              "  gradient allreduce after the backward pass", 1e3 * median(reduce), 100 * median(overlapped));
  std::printf("%-44s %10.1f %12.1f\n", ("1 rank x " + std::to_string(T) + " threads").c_str(), 1e3 * one_rank,
              B / one_rank);
  std::printf("%-44s %10.1f %12.1f\n", ("1 rank x " + std::to_string(N * T) + " threads (the same cores)").c_str(),
              1e3 * one_process, B / one_process);
  std::printf("CPU per step: %.1f ms on rank 0 (x %d ranks = %.1f), %.1f ms for 1 rank alone\n", 1e3 * median(cpu), N,
              1e3 * N * median(cpu), 1e3 * one_rank_times.cpu);
  std::printf("allreduce of %.1f MB: %.1f ms (%.2f GB/s of gradient)\n", allreduce_mb, 1e3 * median(allreduce),
              1e-3 * allreduce_mb / median(allreduce));
  std::printf("ranks=%d\nthreads_per_rank=%d\nbatch=%lld\nparameters=%lld\n", N, T,
              static_cast<long long>(options.batch_size), static_cast<long long>(parameters));
  std::printf("mpi_step_ms=%.2f\nmpi_compute_ms=%.2f\nmpi_wait_ms=%.2f\nmpi_allreduce_ms=%.2f\nmpi_samples_per_s=%.2f\n",
              1e3 * mpi_step, 1e3 * median(compute), 1e3 * median(wait), 1e3 * median(reduce), B / mpi_step);
  std::printf("mpi_overlapped_fraction=%.3f\n", median(overlapped));
  std::printf("one_rank_step_ms=%.2f\none_rank_samples_per_s=%.2f\n", 1e3 * one_rank, B / one_rank);
  std::printf("one_process_all_threads_step_ms=%.2f\none_process_all_threads_samples_per_s=%.2f\n", 1e3 * one_process,
              B / one_process);
  std::printf("scaling_efficiency=%.3f\n", one_rank / (N * mpi_step));
  // CPU time is less sensitive to other load on the machine: one rank's CPU per step against
  // the N ranks' (rank 0's times N) for the same global batch.
  std::printf("mpi_cpu_ms_per_rank=%.2f\none_rank_cpu_ms=%.2f\ncpu_scaling_efficiency=%.3f\n", 1e3 * median(cpu),
              1e3 * one_rank_times.cpu, one_rank_times.cpu / (N * median(cpu)));
  std::printf("one_process_all_threads_cpu_ms=%.2f\ncpu_ratio_vs_one_process_same_cores=%.3f\n",
              1e3 * one_process_times.cpu, one_process_times.cpu / (N * median(cpu)));
  std::printf("ratio_vs_one_process_same_cores=%.3f\n", one_process / mpi_step);
  std::printf("allreduce_mb=%.1f\nallreduce_ms=%.2f\n", allreduce_mb, 1e3 * median(allreduce));
  return 0;
}

}  // namespace dg::bench
