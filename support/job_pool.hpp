#pragma once
// A batch of independent jobs on a few threads: the pool of the batch commands (one pull, one model per
// thread), written once.
//
// Rationale.
// - Jobs are taken in index order, each by the first free worker, so a batch of unequal jobs keeps every
//   worker busy; what a job writes goes to its own slot (results[k]), so the outcome does not depend on
//   which worker ran it or when.
// - A job that throws does not stop the others: every job runs, then the exception of the lowest failing
//   index is rethrown, the one a serial loop would have stopped at first. A caller that reports each
//   failure on its own (a sweep writing the speeds that ended) takes them all from run_jobs_keeping_errors.
// - No queue, no futures: the caller sizes the pool (resolve_threads) and sees only run_jobs return.
#include <cstddef>
#include <exception>
#include <functional>
#include <vector>

namespace plantdem::support {

/// `requested` when positive, else the machine's hardware threads (at least 1).
int resolve_threads(int requested);

/// Runs job(k) for every k in [0, n) on `workers` threads (at least 1, at most n), in index order as the
/// workers free up, and returns when all have finished. Rethrows the exception of the lowest k whose
/// job threw, after every job has run.
void run_jobs(std::size_t n, int workers, const std::function<void(std::size_t)>& job);

/// As run_jobs, but returns each job's exception (null for the jobs that ended) instead of rethrowing.
std::vector<std::exception_ptr> run_jobs_keeping_errors(std::size_t n, int workers,
                                                        const std::function<void(std::size_t)>& job);

}  // namespace plantdem::support
