// Data-parallel training over processes ("ranks", e.g. started by `mpirun -np N dg-train`).
//
// train.batch_size stays the global batch: rank r takes the near-equal share batch_share(B, r, N)
// of every batch of the one data order, computes the gradient of its share (the random draws of
// each sample are the ones it gets in the whole batch: diffusion/trainer.hpp BatchShare), the
// ranks sum the gradients (GradientSum), and every rank applies the same AdamW step, so the
// weights stay identical on all ranks and equal, up to the order of the float sums, those of
// one process at the same global batch.
//
// Communicator is what the loop needs from the ranks; SingleProcess is the one-process case
// (no MPI at all) and src/mpi/ implements it with MPI (the DG_MPI build option).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "nn/adamw.hpp"

DG_NAMESPACE_BEGIN

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Sums each buffer over all ranks in place; every rank gets the sums. The buffers are reduced
  // in the order given, the same on every rank (buckets of one flattened gradient).
  virtual void sum(const std::vector<float*>& buffers, const std::vector<int64_t>& sizes) = 0;
  virtual void sum(double* values, int64_t n) = 0;
  bool any(bool flag);  // true on every rank when it is true on one
  // Whether every rank holds this value (e.g. a checksum of the weights, which must not drift).
  virtual bool same_on_all(uint64_t value) = 0;
  // Blocks until every rank has arrived here (the run folder is ready, etc.).
  virtual void barrier() = 0;
  // Ends every rank's process with `code` (an error on one rank must not leave the others
  // waiting in a collective).
  [[noreturn]] virtual void abort(int code) = 0;
};

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(const std::vector<float*>&, const std::vector<int64_t>&) override {}
  void sum(double*, int64_t) override {}
  bool same_on_all(uint64_t) override { return true; }
  void barrier() override {}
  [[noreturn]] void abort(int code) override;
};

// A hash of the parameters' bits (FNV-1a): equal on every rank while their weights agree.
uint64_t parameter_checksum(const AdamW& optim);

// Samples [first, first + count) of a batch of `batch` for rank `rank` of `ranks`: the first
// batch % ranks ranks get one more sample than the others.
struct Share {
  int64_t first = 0, count = 0;
};
Share batch_share(int64_t batch, int rank, int ranks);

// Sums the ranks' gradients of AdamW's parameters after a share's backward pass.
class GradientSum {
 public:
  // bucket_bytes: the gradient is flattened in parameter order and summed in buckets of about
  // this size, all in flight at once.
  GradientSum(AdamW& optim, Communicator& comm, int64_t bucket_bytes = int64_t{8} << 20);

  // `fraction` = this rank's share of the global batch: its mean-loss gradient is scaled by it,
  // so that the sum over the ranks is the global batch's mean-loss gradient. A parameter gets a
  // gradient when any rank's share gave it one. Returns the global batch's loss.
  double operator()(double share_loss, double fraction);

  double wait_seconds = 0;       // in the first (small) sum: waiting for the slowest rank
  double allreduce_seconds = 0;  // summing the gradient buckets
 private:
  AdamW& optim_;
  Communicator& comm_;
  std::vector<float> flat_;  // (parameters,) the gradients in parameter order
  std::vector<std::pair<int64_t, int64_t>> buckets_;  // (begin, size) into flat_
};

DG_NAMESPACE_END
