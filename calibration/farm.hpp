#pragma once
// The MPI world of a calibration: under `mpirun -np N` (Open MPI's OMPI_COMM_WORLD_SIZE or PMI_SIZE in
// the environment) the ranks share every batch of simulations as a static task farm; otherwise one rank.
//
// Rationale. MPI is used through three collective calls only (a sum of doubles, a count of failed
// ranks, a barrier), in the C API, so the calibration code stays the same with and without MPI and a
// build without MPI still runs every plan (serially, with a warning when started under mpirun).
#include <vector>

namespace plantdem::calibration {

class Farm {
 public:
  /// `use_mpi`: initialise MPI when launched by mpirun (false: always one rank, e.g. in unit tests).
  explicit Farm(bool use_mpi = true);
  ~Farm();
  Farm(const Farm&) = delete;
  Farm& operator=(const Farm&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Element-wise sum over all ranks, in place.
  void sum(std::vector<double>& v) const;
  /// Number of ranks passing `failed` = true.
  int failures(bool failed) const;
  void barrier() const;

 private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace plantdem::calibration
