// Throughput driver for bench/solver_vs_liggghts.sh: builds the trough scenario, runs `nrelax` untimed
// steps (histories rebuild, as the peer deck does), then times `nbench` steps of World::step() alone.
// Prints particle-steps/s, contacts, neighbour rebuilds and heap bytes per particle.
//   plantdem_trough_bench SCENARIO.toml [nbench=10000] [nrelax=2000] [threads=0]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "solver/error.hpp"
#include "solver/scenario/scenario.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: plantdem_trough_bench SCENARIO.toml [nbench] [nrelax] [threads]\n";
    return 2;
  }
  const long nbench = argc > 2 ? std::atol(argv[2]) : 10000;
  const long nrelax = argc > 3 ? std::atol(argv[3]) : 2000;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 0;
  try {
    auto spec = plantdem::scenario::parse_scenario_file(argv[1]);
    spec.simulation.threads = threads;  // 0: as many as OpenMP reports
    plantdem::dem::World w = plantdem::scenario::build_world(spec);
    w.run_steps(nrelax);
    const long rebuilds0 = w.rebuild_count();
    auto cpu_now = [] {
      timespec ts;
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    w.run_steps(nbench);
    const double loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_now() - c0;
    const double n = w.particles().size();
    std::printf("threads = %d\n", w.threads());
    std::printf("particles = %.0f\n", n);
    std::printf("dt_s = %.6g\n", w.dt());
    std::printf("contacts = %d\n", w.contact_count());
    std::printf("rebuilds_timed = %ld\n", w.rebuild_count() - rebuilds0);
    std::printf("loop_time_s = %.4f\n", loop);
    std::printf("cpu_time_s = %.4f\n", cpu);
    std::printf("particle_steps_per_s = %.5e\n", n * static_cast<double>(nbench) / loop);
    // CPU-time throughput per thread: a figure the other loads on a shared machine disturb less.
    std::printf("particle_steps_per_cpu_s = %.5e\n", n * static_cast<double>(nbench) / cpu);
    std::printf("bytes_per_particle = %.0f\n", static_cast<double>(w.memory_bytes()) / n);
    std::printf("state_hash = %016llx\n", static_cast<unsigned long long>(w.state_hash()));
  } catch (const std::exception& e) {
    std::cerr << "plantdem_trough_bench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
