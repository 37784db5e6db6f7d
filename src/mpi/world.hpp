// The ranks of this job (train/distributed.hpp): MPI's world when the program was started by
// an MPI launcher (mpirun, mpiexec, Slurm's srun) and built with MPI (DG_MPI), else this process
// alone, without a single MPI call, so that a program run by hand behaves as it always has.
#pragma once
#include <cstdlib>
#include <memory>
#include <string>

#include "train/distributed.hpp"

DG_NAMESPACE_BEGIN

// The process count an MPI launcher announced to this process, 0 when none did (Open MPI's
// mpirun, MPICH/Hydra and Slurm's PMI set these).
inline int launcher_world_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  if (std::getenv("PMIX_RANK")) {  // srun --mpi=pmix announces the size through Slurm
    const char* n = std::getenv("SLURM_STEP_NUM_TASKS");
    return n ? std::atoi(n) : 1;
  }
  return 0;
}

#ifdef DG_HAVE_MPI
// MPI_Init and the world communicator (mpi_world.cpp). A collective operation that has not
// completed after timeout_seconds ends the job with an error naming it.
std::unique_ptr<Communicator> join_mpi_world(double timeout_seconds);
#endif

inline std::unique_ptr<Communicator> join_world(double timeout_seconds) {
#ifdef DG_HAVE_MPI
  if (launcher_world_size() > 0) return join_mpi_world(timeout_seconds);
#else
  DG_CHECK(launcher_world_size() <= 1, "started as one of ", launcher_world_size(),
           " processes by an MPI launcher, but this build has no MPI: each process would train on its own and "
           "they would overwrite each other's files. Install Open MPI (libopenmpi-dev, openmpi-bin; "
           "scripts/setup.sh does) and rebuild with -DDG_MPI=ON");
#endif
  return std::make_unique<SingleProcess>();
}

DG_NAMESPACE_END
