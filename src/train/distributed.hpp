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
#include <unordered_map>
#include <vector>

#include "diffusion/trainer.hpp"
#include "nn/adamw.hpp"

DG_NAMESPACE_BEGIN

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Starts summing `buffer` over all ranks in place (every rank gets the sums) and returns at
  // once; the sum is complete after finish_sums(). Every rank must start the same sums in the
  // same order (buckets of one flattened gradient).
  virtual void start_sum(float* buffer, int64_t n) = 0;
  // Moves the started sums on without waiting (MPI progresses only inside its calls).
  virtual void progress() = 0;
  // Waits until every started sum is complete.
  virtual void finish_sums() = 0;
  // start_sum of each buffer in the order given, then finish_sums.
  void sum(const std::vector<float*>& buffers, const std::vector<int64_t>& sizes);
  virtual void sum(double* values, int64_t n) = 0;  // blocking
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
  void start_sum(float*, int64_t) override {}
  void progress() override {}
  void finish_sums() override {}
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

// Sums the ranks' gradients of AdamW's parameters, overlapped with the backward pass: the
// gradient is flattened in parameter order into buckets of about bucket_bytes; the backward pass
// completes the last parameters first, so the buckets are started last to first, each as soon
// as its parameters are complete and the bucket after it has been started. That fixed order is
// the same on every rank whatever each rank's timing, as MPI requires. A bucket holding a
// parameter without a gradient (on this rank) starts after the backward pass.
class GradientSum final : public GradientExchange {
 public:
  GradientSum(AdamW& optim, Communicator& comm, int64_t bucket_bytes = int64_t{8} << 20);

  // Before a step: `fraction` = this rank's share of the global batch. Its mean-loss gradient
  // is scaled by it, so that the sum over the ranks is the global batch's mean-loss gradient.
  void begin(double fraction);
  void ready(const std::vector<VarImpl*>& parameters) override;
  // Starts what is left and one small sum (which parameters got a gradient, the loss), then
  // waits for all. A parameter gets a gradient when any rank's share gave it one.
  double finish(double share_loss) override;

  // In finish(): waiting for the slowest rank, and for the part of the sums the backward pass
  // did not hide (the two cannot be told apart here: a bucket completes only once the slowest
  // rank has started it; dg-bench train --mpi separates them with the ranks' compute times).
  double exchange_seconds = 0;
  int64_t values_overlapped = 0;   // gradient values started before the backward pass ended
  int64_t values_summed = 0;       // gradient values started

 private:
  struct Bucket {
    int64_t begin = 0, size = 0;  // into flat_
    int parameters = 0;           // how many slots it holds
    int waiting = 0;              // of them, not complete yet in this step
  };
  void copy_in(size_t slot);      // flat_[slot's range] = fraction · gradient (0 if none)
  void start_ready_buckets(bool all);
  AdamW& optim_;
  Communicator& comm_;
  std::vector<float> flat_;                        // (parameters,) the gradients in parameter order
  std::vector<int64_t> offset_;                    // (slots,) each slot's first value in flat_
  std::vector<int> bucket_of_;                     // (slots,)
  std::vector<Bucket> buckets_;
  std::unordered_map<const VarImpl*, size_t> slot_of_;
  std::vector<char> has_gradient_;                 // (slots,) in this step
  std::vector<char> copied_;                       // (slots,) in this step
  int next_bucket_ = 0;                            // buckets below it are still to start (last first)
  double fraction_ = 1;
};

DG_NAMESPACE_END
