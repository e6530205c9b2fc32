#include "support/task_farm.hpp"

#include <cstdlib>
#include <iostream>

#ifdef PLANTDEM_HAVE_MPI
// The C API only: the deprecated C++ bindings are neither needed nor warning-free.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace plantdem::support {

TaskFarm::TaskFarm(bool use_mpi, const std::string& repeated_work) {
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE");
  if (!use_mpi || !launched) return;
#ifdef PLANTDEM_HAVE_MPI
  (void)repeated_work;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  mpi_ = true;
#else
  std::cerr << "plantdem: warning: started under mpirun, but this plantdem was built without MPI; every rank "
            << repeated_work << "\n";
#endif
}

TaskFarm::~TaskFarm() {
#ifdef PLANTDEM_HAVE_MPI
  if (mpi_) MPI_Finalize();
#endif
}

std::vector<std::size_t> TaskFarm::mine(std::size_t n) const {
  std::vector<std::size_t> out;
  for (std::size_t k = static_cast<std::size_t>(rank_); k < n; k += static_cast<std::size_t>(size_))
    out.push_back(k);
  return out;
}

void TaskFarm::sum(std::vector<double>& v) const {
#ifdef PLANTDEM_HAVE_MPI
  if (mpi_ && !v.empty())
    MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#else
  (void)v;
#endif
}

int TaskFarm::sum(int v) const {
#ifdef PLANTDEM_HAVE_MPI
  int out = v;
  if (mpi_) MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  return out;
#else
  return v;
#endif
}

void TaskFarm::barrier() const {
#ifdef PLANTDEM_HAVE_MPI
  if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

}  // namespace plantdem::support
