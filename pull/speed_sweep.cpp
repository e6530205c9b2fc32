#include "pull/speed_sweep.hpp"

#include <algorithm>

#include "support/format.hpp"
#include "support/job_pool.hpp"

namespace plantdem::pull {

namespace fs = std::filesystem;

namespace {

std::vector<PullResult> run_each(const Model& plant, const SettledBed& bed, const BinConfig& cfg,
                                 const std::vector<PullSpec>& specs, const std::string& where, int threads,
                                 const Progress& say, std::vector<std::exception_ptr>* errors) {
  const int jobs = std::max(1, std::min(static_cast<int>(specs.size()), threads));
  const int per_run = std::max(1, threads / jobs);
  std::vector<PullResult> results(specs.size());
  const auto job = [&](std::size_t k) {
    PullSpec s = specs[k];
    s.threads = per_run;
    results[k] = run_pull(plant, bed, cfg, s, where, say);
  };
  if (errors)
    *errors = support::run_jobs_keeping_errors(specs.size(), jobs, job);
  else
    support::run_jobs(specs.size(), jobs, job);
  return results;
}

/// Removes the shared squeeze's folder when the sweep leaves, by whatever way.
struct RemovedOnExit {
  fs::path dir;
  ~RemovedOnExit() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

bool shares_squeeze(const std::vector<PullSpec>& specs) {
  if (specs.size() < 2) return false;
  return std::all_of(specs.begin(), specs.end(), [](const PullSpec& s) {
    return s.mode == ClampMode::fixed_force && !s.run_dir.empty() && !s.resume && s.checkpoint_interval <= 0.0 &&
           s.interrupt_at <= 0.0;
  });
}

std::vector<PullResult> run_speed_sweep(const Model& plant, const SettledBed& bed, const BinConfig& cfg,
                                        const std::vector<PullSpec>& specs, const std::string& where,
                                        int threads, const fs::path& shared_dir, const Progress& say,
                                        bool share, std::vector<std::exception_ptr>* errors) {
  if (!share || !shares_squeeze(specs)) return run_each(plant, bed, cfg, specs, where, threads, say, errors);
  if (say)
    say("pull: the approach and the squeeze to " + support::format_number("%.4g", specs[0].clamp_force) +
        " N do not depend on the pull speed: run once for the " + std::to_string(specs.size()) +
        " speeds, then each speed from the rise on");
  fs::remove_all(shared_dir);
  const RemovedOnExit cleanup{shared_dir};
  PullSpec lead = specs[0];
  lead.run_dir = shared_dir.string();
  lead.stop_at_rise = true;
  lead.threads = threads;
  const PullResult shared = run_pull(plant, bed, cfg, lead, where, say);
  if (!shared.stopped_at_rise) {
    if (say) say("pull: the squeeze ended before the rise; each speed runs on its own");
    return run_each(plant, bed, cfg, specs, where, threads, say, errors);
  }
  std::vector<PullSpec> rest = specs;
  for (PullSpec& s : rest) {
    fs::create_directories(s.run_dir);
    for (const char* f : {"checkpoint.bin", "run.h5.tmp"})
      fs::copy_file(shared_dir / f, fs::path(s.run_dir) / f, fs::copy_options::overwrite_existing);
    s.resume = true;
    s.from_shared_squeeze = true;
    s.shared_wall_s = shared.wall_seconds;
  }
  std::vector<PullResult> results = run_each(plant, bed, cfg, rest, where, threads, say, errors);
  for (std::size_t k = 0; k < rest.size(); ++k) {
    std::error_code ec;  // the checkpoint was this sweep's, not one the user asked for
    fs::remove(fs::path(rest[k].run_dir) / "checkpoint.bin", ec);
    if (errors && (*errors)[k]) continue;
    results[k].spec = specs[k];
    results[k].notes.push_back("approach and squeeze shared with the other speeds of this sweep (" +
                               support::format_number("%.0f", shared.wall_seconds) +
                               " s wall, counted in wall_s): continued from the rise start at t = " +
                               support::format_number("%.4f", shared.t_pull_start) + " s");
  }
  return results;
}

}  // namespace plantdem::pull
