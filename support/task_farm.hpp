#pragma once
// The MPI world of a command that shares its jobs between ranks: under `mpirun -np N` (Open MPI's
// OMPI_COMM_WORLD_SIZE or PMI_SIZE in the environment) N ranks, otherwise one.
//
// Rationale.
// - A static task farm: job k of a batch runs on rank k mod N, so the same job always lands on the same
//   rank and nothing is sent but the results the callers reduce. What a job makes stays a caller's
//   business (files a rank writes, numbers summed over the ranks).
// - MPI is used through a few collective calls only (sums of doubles and of integers, a barrier), in the
//   C API, so the callers' code is the same with and without MPI. A build without MPI still runs every
//   command serially, with a warning when started under mpirun (every rank then repeats the whole work).
#include <cstddef>
#include <string>
#include <vector>

namespace plantdem::support {

class TaskFarm {
 public:
  /// `use_mpi`: initialise MPI when launched by mpirun (false: always one rank, e.g. in unit tests).
  /// `repeated_work` names what every rank repeats in a build without MPI ("runs the whole
  /// calibration"), for the warning.
  explicit TaskFarm(bool use_mpi, const std::string& repeated_work);
  ~TaskFarm();
  TaskFarm(const TaskFarm&) = delete;
  TaskFarm& operator=(const TaskFarm&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Whether job `k` of a batch runs on this rank (k mod size).
  bool owns(std::size_t k) const { return static_cast<int>(k % static_cast<std::size_t>(size_)) == rank_; }
  /// The jobs of a batch of `n` this rank runs: rank, rank + size, ...
  std::vector<std::size_t> mine(std::size_t n) const;
  /// Element-wise sum over all ranks, in place.
  void sum(std::vector<double>& v) const;
  /// Sum of `v` over all ranks.
  int sum(int v) const;
  /// Number of ranks passing `failed` = true.
  int failures(bool failed) const { return sum(failed ? 1 : 0); }
  void barrier() const;

 private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace plantdem::support
