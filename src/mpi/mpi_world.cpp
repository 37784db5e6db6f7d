// Communicator over MPI_COMM_WORLD. Every collective is non-blocking and waited for with a
// deadline: a rank that died or hangs ends the job with a message instead of a silent hang.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <thread>

#include "mpi/world.hpp"
#include "tensor/timing.hpp"

DG_NAMESPACE_BEGIN

namespace {

class MpiWorld final : public Communicator {
 public:
  explicit MpiWorld(double timeout_seconds) : timeout_(timeout_seconds) {
    int initialised = 0;
    MPI_Initialized(&initialised);
    DG_CHECK(!initialised, "MPI was initialised twice");
    int provided = 0;
    // Only the main thread calls MPI; OpenMP threads do the arithmetic.
    DG_CHECK(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) == MPI_SUCCESS, "MPI_Init failed");
    MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiWorld() override {
    // After an error the process ends without MPI_Finalize (a collective the other ranks may
    // never reach); the caller has called abort() when the others must be ended.
    if (std::uncaught_exceptions() > 0) return;
    MPI_Comm_free(&comm_);
    MPI_Finalize();
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void start_sum(float* buffer, int64_t n) override {
    DG_CHECK(n <= int64_t{1} << 30, "a gradient bucket of ", n, " values is too large for MPI");
    pending_.emplace_back();
    MPI_Iallreduce(MPI_IN_PLACE, buffer, static_cast<int>(n), MPI_FLOAT, MPI_SUM, comm_, &pending_.back());
  }
  void progress() override {
    if (pending_.empty()) return;
    int done = 0;
    MPI_Testall(static_cast<int>(pending_.size()), pending_.data(), &done, MPI_STATUSES_IGNORE);
  }
  void finish_sums() override {
    wait(pending_, "summing the gradients (MPI_Iallreduce)");
    pending_.clear();
  }
  void sum(double* values, int64_t n) override {
    std::vector<MPI_Request> requests(1);
    MPI_Iallreduce(MPI_IN_PLACE, values, static_cast<int>(n), MPI_DOUBLE, MPI_SUM, comm_, &requests[0]);
    wait(requests, "a step's exchange between the ranks (MPI_Iallreduce)");
  }
  bool same_on_all(uint64_t value) override {
    uint64_t range[2] = {value, ~value};  // max of value and of its complement: max and min
    std::vector<MPI_Request> requests(1);
    MPI_Iallreduce(MPI_IN_PLACE, range, 2, MPI_UINT64_T, MPI_MAX, comm_, &requests[0]);
    wait(requests, "comparing the ranks' weights (MPI_Iallreduce)");
    return range[0] == ~range[1];
  }
  void barrier() override {
    std::vector<MPI_Request> requests(1);
    MPI_Ibarrier(comm_, &requests[0]);
    wait(requests, "waiting for all ranks (MPI_Ibarrier)");
  }
  [[noreturn]] void abort(int code) override {
    std::fflush(stdout);
    std::fflush(stderr);
    MPI_Abort(comm_, code);
    std::exit(code);
  }

 private:
  // Polls until every request completed (polling is what makes MPI progress); after the first
  // millisecond it sleeps between polls, so that a rank waiting for a slow one leaves the core
  // to it. The sleep grows with the wait (a twentieth of it, 50 us to 2 ms): a wait of seconds
  // (a validation, a checkpoint, dg-bench's one-process baseline) wakes 500 times a second
  // instead of 20,000, whose wake-ups stalled the other process's thread team by 40 %, and no
  // wait is lengthened by more than about 5 %. Past the deadline the job ends.
  void wait(std::vector<MPI_Request>& requests, const char* what) {
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      int done = 0;
      MPI_Testall(static_cast<int>(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE);
      if (done) return;
      const double waited = seconds_since(t0);
      if (waited > timeout_) {
        std::fprintf(stderr,
                     "error: rank %d of %d: %s has not completed after %.0f s: another rank has died or hangs "
                     "(--collective-timeout sets this limit); ending the job\n",
                     rank_, size_, what, timeout_);
        abort(3);
      }
      if (waited > 1e-3)
        std::this_thread::sleep_for(std::chrono::duration<double>(std::clamp(waited / 20, 50e-6, 2e-3)));
    }
  }

  MPI_Comm comm_ = MPI_COMM_NULL;
  std::vector<MPI_Request> pending_;  // the started sums (start_sum), completed by finish_sums
  int rank_ = 0, size_ = 1;
  double timeout_;
};

}  // namespace

std::unique_ptr<Communicator> join_mpi_world(double timeout_seconds) {
  DG_CHECK(timeout_seconds > 0, "the collective timeout must be positive, got ", timeout_seconds);
  return std::make_unique<MpiWorld>(timeout_seconds);
}

DG_NAMESPACE_END
