// Batches of pulls (pull/simulate.hpp): the cache served first, the beds settled once, the rest run on
// a pool of threads, one pull per worker.
#include "pull/simulate.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"
#include "support/job_pool.hpp"

namespace plantdem::pull {

namespace {

/// Reads back every job already in the cache folder (created if missing); done[k] marks them.
void serve_from_cache(const std::filesystem::path& dir, const std::vector<PreparedJob>& prep,
                      const std::vector<SimJob>& jobs, std::vector<PullResult>& results,
                      std::vector<bool>& done, const Progress& say) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(dir.string(), "cannot create the pull cache folder: " + ec.message(),
                     "give a writable folder");
  for (std::size_t k = 0; k < prep.size(); ++k) {
    const std::filesystem::path f = result_cache_file(dir, prep[k].key);
    std::ifstream in(f);
    if (!in) continue;
    std::stringstream ss;
    ss << in.rdbuf();
    if (auto r = parse_result_cache(ss.str(), prep[k].key, jobs[k].spec)) {
      results[k] = std::move(*r);
      done[k] = true;
    } else {
      say("simulate: " + f.string() + " is not a complete cache entry; simulating that pull again");
    }
  }
}

/// Each distinct bed of the jobs to run, prepared once, before the pool, on every thread of the batch.
std::map<std::string, SettledBed> settle_beds(const std::vector<PreparedJob>& prep,
                                              const std::vector<std::size_t>& todo, const SimOptions& opt,
                                              const std::string& plant_where, const Progress& say,
                                              int threads) {
  const std::filesystem::path bed_dir = opt.bed_cache.empty() ? default_bed_cache() : opt.bed_cache;
  std::map<std::string, SettledBed> beds;
  for (std::size_t k : todo) {
    const PreparedJob& p = prep[k];
    if (beds.count(p.bed)) continue;
    // The bin's X3-X5 do not shape a bed (bed_key leaves them out), so the job's own bin serves.
    beds.emplace(p.bed, prepare_bed(p.bed_plant, p.cfg, bed_dir, plant_where, say, threads));
  }
  return beds;
}

}  // namespace

std::vector<PullResult> simulate(const Model& plant, const std::string& plant_where,
                                 const std::vector<SimJob>& jobs, const SimOptions& opt) {
  using clock = std::chrono::steady_clock;
  std::mutex say_mutex;  // progress lines come from every worker
  const Progress say = [&](const std::string& line) {
    if (!opt.progress) return;
    std::lock_guard<std::mutex> lock(say_mutex);
    opt.progress(line);
  };
  // Everything is checked, and every key known, before anything runs.
  std::vector<PreparedJob> prep;
  prep.reserve(jobs.size());
  for (const SimJob& job : jobs) {
    prep.push_back(prepare_job(plant, plant_where, job, opt));
    prep.back().key = job_key(plant, prep.back(), job.variant);
  }
  const std::size_t n = jobs.size();
  std::vector<PullResult> results(n);
  std::vector<bool> done(n, false);
  if (!opt.cache_dir.empty()) serve_from_cache(opt.cache_dir, prep, jobs, results, done, say);
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < n; ++k)
    if (!done[k]) todo.push_back(k);
  const int threads = support::resolve_threads(opt.threads);
  const int workers = std::max(1, std::min(static_cast<int>(todo.size()), threads));
  const int per_run = std::max(1, threads / workers);
  say("simulate: " + std::to_string(n) + " pull(s), " + std::to_string(n - todo.size()) +
      " from the cache, " + std::to_string(todo.size()) + " to run (" + std::to_string(workers) +
      " at a time, " + std::to_string(per_run) + " thread(s) each)");
  if (todo.empty()) return results;
  const std::map<std::string, SettledBed> beds = settle_beds(prep, todo, opt, plant_where, say, threads);

  std::mutex mutex;  // results and the finished count
  std::size_t finished = 0;
  const auto t0 = clock::now();
  support::run_jobs(todo.size(), workers, [&](std::size_t i) {
    const std::size_t k = todo[i];
    const std::string tag = "simulate [" + std::to_string(k + 1) + "/" + std::to_string(n) + "] " +
                            support::format_number("%g", jobs[k].spec.speed) + " m/s";
    const PreparedJob& p = prep[k];
    PullSpec s = p.spec;
    s.threads = per_run;
    const Progress inner = [&](const std::string& line) { say(tag + ": " + line); };
    PullResult r = run_pull(p.plant, beds.at(p.bed), p.cfg, s, plant_where, inner);
    r.spec = jobs[k].spec;
    if (!opt.cache_dir.empty())
      write_text_atomically(result_cache_file(opt.cache_dir, p.key), result_cache_text(r, p.key));
    std::lock_guard<std::mutex> lock(mutex);
    results[k] = std::move(r);
    ++finished;
    const double wall = std::chrono::duration<double>(clock::now() - t0).count();
    const double left = wall / static_cast<double>(finished) * static_cast<double>(todo.size() - finished);
    char buf[160];
    std::snprintf(buf, sizeof buf, ": done in %.1f s (%zu of %zu run, about %.0f s left)",
                  results[k].wall_seconds, finished, todo.size(), left);
    say(tag + buf);
  });
  return results;
}

support::Recording to_recording(const PullResult& r, const std::string& source) {
  support::Recording rec;
  rec.source = source;
  rec.condition.pull_speed = r.spec.speed;
  rec.condition.clamp_mode = r.spec.mode == ClampMode::fixed_force ? support::ClampMode::fixed_force
                                                                   : support::ClampMode::until_no_slip;
  if (r.spec.mode == ClampMode::fixed_force) rec.condition.clamp_force = r.spec.clamp_force;
  rec.header["pull_speed_m_s"] = support::exact(r.spec.speed);
  rec.header["clamp_mode"] = clamp_mode_name(r.spec.mode);
  if (r.spec.mode == ClampMode::fixed_force) rec.header["clamp_force_N"] = support::exact(r.spec.clamp_force);
  rec.header["simulated"] = "true";
  rec.header["quick"] = r.config == "quick" ? "true" : "false";
  const std::size_t n = r.samples.size();
  std::vector<double> l1(n), l2(n), l(n), c(n), eta(n);
  rec.t.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sample& s = r.samples[i];
    rec.t[i] = s.t;
    l1[i] = s.f_l1;
    l2[i] = s.f_l2;
    l[i] = s.f_l1 + s.f_l2;
    c[i] = s.f_c;
    eta[i] = s.eta;
  }
  rec.channels["F_L1"] = std::move(l1);
  rec.channels["F_L2"] = std::move(l2);
  rec.channels["F_L"] = std::move(l);
  rec.channels["F_C"] = std::move(c);
  rec.channels["eta"] = std::move(eta);
  rec.units = {{"time", "s"}, {"F_L1", "N"}, {"F_L2", "N"}, {"F_L", "N"}, {"F_C", "N"}, {"eta", ""}};
  return rec;
}

}  // namespace plantdem::pull
