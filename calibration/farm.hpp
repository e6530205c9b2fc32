#pragma once
// The MPI world of a calibration: the project's task farm (support/task_farm.hpp). Under
// `mpirun -np N` the ranks share every batch of simulations (job k on rank k mod N); otherwise one rank,
// and a build without MPI still runs every plan (serially, with a warning when started under mpirun).
#include "support/task_farm.hpp"

namespace plantdem::calibration {

class Farm : public support::TaskFarm {
 public:
  /// `use_mpi`: initialise MPI when launched by mpirun (false: always one rank, e.g. in unit tests).
  explicit Farm(bool use_mpi = true) : support::TaskFarm(use_mpi, "runs the whole calibration") {}
};

}  // namespace plantdem::calibration
