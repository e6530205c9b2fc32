#include "support/job_pool.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace plantdem::support {

int resolve_threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

std::vector<std::exception_ptr> run_jobs_keeping_errors(std::size_t n, int workers,
                                                        const std::function<void(std::size_t)>& job) {
  std::mutex mutex;
  std::size_t next = 0;
  std::vector<std::exception_ptr> errors(n);
  const std::size_t threads = std::min(n, static_cast<std::size_t>(std::max(1, workers)));
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (std::size_t w = 0; w < threads; ++w)
    pool.emplace_back([&]() {
      while (true) {
        std::size_t k;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (next >= n) return;
          k = next++;
        }
        try {
          job(k);
        } catch (...) {
          errors[k] = std::current_exception();
        }
      }
    });
  for (auto& t : pool) t.join();
  return errors;
}

void run_jobs(std::size_t n, int workers, const std::function<void(std::size_t)>& job) {
  for (auto& e : run_jobs_keeping_errors(n, workers, job))
    if (e) std::rethrow_exception(e);
}

}  // namespace plantdem::support
