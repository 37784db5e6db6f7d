// dg-bench train --mpi (bench/train_mpi.cpp): the data-parallel step under mpirun.
#pragma once
#include "config.hpp"
#include "train/training_run.hpp"

namespace dg::bench {

// Every rank calls it; rank 0 prints. steps: timed steps per mode; allreduce_mb: the size of the
// gradient whose allreduce is timed alone.
int train_mpi(const Config& config, const TrainingRunOptions& options, const WindowDataset& data, int steps,
              double allreduce_mb, double timeout_seconds);

}  // namespace dg::bench
