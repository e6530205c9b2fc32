// The pull of the compact test plant (pull/compact_plant.hpp), timed: the quick configuration by
// default, the paper's trough with --paper. One pull per speed; the bed is settled once per cache
// folder. Prints wall time, particles, steps, particle-steps per second and peak memory as a table;
// with --max-time T the pull stops after T s simulated and the table extrapolates the wall time of the
// paper's 3 s (the time per step is flat once the pull is under way).
// --effect NAME[:PARAM=VALUE,...] (repeatable) switches on an effect of the effects library in every pull.
// --bond-step-fraction F sets the pull's fraction of the critical bond step (default 0.8).
// --zone D,V sets the active zone (pull/soil_bed.hpp ZoneSpec): wake distance D soil diameters, wake
// speed V m/s; --zone off integrates every soil sphere. --subcycle on|off: bond substeps
// (BinConfig::subcycle_bonds). --soil-step on|off: the soil's Rayleigh step sets the step
// (BinConfig::soil_step). Defaults: the configuration's.
// --model FILE.h5 pulls a built plant (`plantdem build`) instead of the compact one, e.g. the paper's
// plant in the paper's trough with --paper; --clamp-force F holds F (paper 3.3) instead of closing until
// no slip; --seed K is the bed's seed (default 1, as `plantdem pull`); --gap G the plates' start
// clearance, m. With --max-time these time a window of a pull whose bed is cached, to compare two builds
// on the same work.
// Usage: plantdem_pull_quick [--paper] [--model FILE.h5] [--clamp-force F] [--seed K] [--gap G] [--max-time T]
//                           [--cache DIR] [--out DIR] [--effect E]... [--bond-step-fraction F]
//                           [--zone D,V] [--subcycle on|off] [--soil-step on|off]
//                           [--rayleigh-fraction F] [SPEED...]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/pull_output.hpp"
#include "pull/soil_bed.hpp"
#include "solver/io/model_file.hpp"

int main(int argc, char** argv) {
  using namespace plantdem::pull;
  std::string cache = "/tmp/plantdem-bench-beds", run = "/tmp/plantdem-bench-pull";
  bool paper = false;
  double max_time = 0.0, bond_fraction = 0.0;
  std::vector<double> speeds;
  std::vector<EffectSetting> effects;
  std::optional<ZoneSpec> zone_set;
  ZoneSpec zone;
  int subcycle = -1;               // --subcycle on|off; -1: the configuration's
  int soil_step = -1;              // --soil-step on|off; -1: the configuration's
  double rayleigh_fraction = 0.0;  // --rayleigh-fraction F; 0: the configuration's
  std::string model_file;          // --model FILE.h5; empty: the compact plant
  double clamp_force = 0.0;        // --clamp-force F; 0: until no slip
  long seed = 1;                   // --seed K
  double gap = 0.0;                // --gap G; 0: the configuration's
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--paper") paper = true;
    else if (a == "--max-time" && k + 1 < argc) max_time = std::atof(argv[++k]);
    else if (a == "--cache" && k + 1 < argc) cache = argv[++k];
    else if (a == "--model" && k + 1 < argc) model_file = argv[++k];
    else if (a == "--clamp-force" && k + 1 < argc) clamp_force = std::atof(argv[++k]);
    else if (a == "--seed" && k + 1 < argc) seed = std::atol(argv[++k]);
    else if (a == "--gap" && k + 1 < argc) gap = std::atof(argv[++k]);
    else if (a == "--bond-step-fraction" && k + 1 < argc) bond_fraction = std::atof(argv[++k]);
    else if (a == "--out" && k + 1 < argc) run = argv[++k];
    else if (a == "--rayleigh-fraction" && k + 1 < argc) rayleigh_fraction = std::atof(argv[++k]);
    else if (a == "--subcycle" && k + 1 < argc) subcycle = std::string(argv[++k]) == "on" ? 1 : 0;
    else if (a == "--soil-step" && k + 1 < argc) soil_step = std::string(argv[++k]) == "on" ? 1 : 0;
    else if (a == "--zone" && k + 1 < argc) {  // --zone D,V: wake distance (soil diameters), wake speed (m/s)
      const std::string z = argv[++k];
      zone.enabled = z != "off";
      zone.wake_diameters = std::atof(z.c_str());
      if (z.find(',') != std::string::npos) zone.wake_speed = std::atof(z.c_str() + z.find(',') + 1);
      zone_set = zone;
    }
    else if (a == "--effect" && k + 1 < argc) {
      const std::string e = argv[++k];
      EffectSetting s;
      s.name = e.substr(0, e.find(':'));
      for (size_t at = e.find(':'); at != std::string::npos;) {
        const size_t end = e.find(',', at + 1), eq = e.find('=', at + 1);
        s.params[e.substr(at + 1, eq - at - 1)] = std::atof(e.substr(eq + 1, end - eq - 1).c_str());
        at = end;
      }
      effects.push_back(s);
    }
    else speeds.push_back(std::atof(argv[k]));
  }
  if (speeds.empty()) speeds.push_back(0.3);
  const plantdem::Model plant = model_file.empty() ? compact_plant() : plantdem::io::read_model(model_file);
  const std::string name = model_file.empty() ? std::string("compact_plant") : model_file;
  BinConfig cfg = paper ? paper_bin() : quick_bin();
  cfg.soil.seed = static_cast<std::uint64_t>(seed);
  if (bond_fraction > 0.0) cfg.bond_step_fraction = bond_fraction;
  if (zone_set) cfg.zone = *zone_set;
  if (subcycle >= 0) cfg.subcycle_bonds = subcycle == 1;
  if (soil_step >= 0) cfg.soil_step = soil_step == 1;
  if (rayleigh_fraction > 0.0) cfg.rayleigh_fraction = rayleigh_fraction;
  auto say = [](const std::string& s) { std::cerr << s << "\n"; };
  const auto t0 = std::chrono::steady_clock::now();
  const SettledBed bed = prepare_bed(plant, cfg, cache, name, say, 0);  // threads: OMP_NUM_THREADS
  const double settle_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("| config | speed m/s | particles | steps | simulated s | wall s | particle-steps/s | wall for 3 s simulated | F_L peak N | F_C N | out |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (double v : speeds) {
    PullSpec spec;
    spec.speed = v;
    if (!paper) apply_quick(spec);
    spec.max_time = max_time;
    if (gap > 0.0) spec.plates.gap = gap;
    if (clamp_force > 0.0) {
      spec.mode = ClampMode::fixed_force;
      spec.clamp_force = clamp_force;
    }
    spec.effects = effects;
    spec.threads = 0;  // OMP_NUM_THREADS
    const PullResult r = run_pull(plant, bed, cfg, spec, name, say);
    write_run(run + "/" + cfg.name + "_v" + std::to_string(v), r, bed, cfg, {name, "", "plantdem_pull_quick"});
    const double sim = r.samples.back().t;
    std::printf("| %s | %.2f | %d | %ld | %.3f | %.1f | %.3g | %.0f s | %.1f | %.1f | %s |\n", cfg.name.c_str(), v,
                r.particles_start, r.steps, sim, r.wall_seconds,
                static_cast<double>(r.particles_start) * static_cast<double>(r.steps) / r.wall_seconds, r.wall_seconds / sim * 3.0,
                r.f_l_peak, r.f_c_slip_stop, r.detached ? "yes" : "no");
    for (const std::string& note : r.notes)
      if (note.rfind("active zone", 0) == 0 || note.rfind("bond substeps", 0) == 0 ||
          note.rfind("neighbour lists", 0) == 0)
        std::printf("%s\n", note.c_str());
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("bed: %s, %zu soil spheres, %s (settle wall %.1f s); peak memory %.0f MB\n", bed.key.c_str(),
              bed.x.size(), bed.from_cache ? "from cache" : "settled now", settle_wall,
              static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}
