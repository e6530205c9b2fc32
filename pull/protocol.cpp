// The clamp-and-pull protocol's entry points: input checks and the run; see protocol.hpp for the
// protocol, the sensors and the checks, and pull_run.hpp for the run phase by phase.
#include "pull/protocol.hpp"


#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pull/clamp_site.hpp"
#include "pull/pull_run.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

// Numbers in the pull's messages: four significant digits.
std::string num(double v) { return support::format_number("%.4g", v); }

}  // namespace

void apply_quick(PullSpec& spec) { spec.plates.gap = 0.0005; }

const char* clamp_mode_name(ClampMode m) {
  return m == ClampMode::fixed_force ? "fixed_force" : "until_no_slip";
}

void validate_pull(const Model& plant, const BinConfig& cfg, const PullSpec& s,
                   const std::string& model_where) {
  validate_effects(plant.effects, s.sample_interval, model_where + " (effects)");
  validate_effects(pull_effects(plant, s.effects), s.sample_interval, "effects");
  if (!(s.speed > 0.0 && s.speed <= kMaxPullSpeed))
    throw InputError("--speed",
                     "pull speed " + num(s.speed) + " m/s; it must be positive and at most " + num(kMaxPullSpeed) +
                         " m/s, allowed range (0, " + num(kMaxPullSpeed) +
                         "] m/s (faster, the plant is out before the clamp's slip ratio settles)",
                     "give the platform's rise speed in m/s, e.g. --speed 0.3 (paper: 0.1-0.5)");
  if (!(s.clamp_speed > 0.0)) throw InputError("clamp_speed", "must be positive", "paper: 0.012 m/s");
  if (s.mode == ClampMode::fixed_force && !(s.clamp_force > 0.0 && std::isfinite(s.clamp_force)))
    throw InputError("--clamp-force", "clamp force " + num(s.clamp_force) + " N; it must be positive",
                     "give the force the plates hold in N, e.g. --clamp-force 300 (paper 3.3)");
  if (!(s.sample_interval > 0.0)) throw InputError("--sample-rate", "must be positive", "e.g. 1000 Hz");
  if (!(s.checkpoint_interval >= 0.0) || !std::isfinite(s.checkpoint_interval))
    throw InputError("--checkpoint-interval",
                     "checkpoint interval " + num(s.checkpoint_interval) + " s; it must be 0 or positive",
                     "give the simulated time between checkpoints in s, e.g. 0.1");
  if ((s.checkpoint_interval > 0.0 || s.resume) && s.run_dir.empty())
    throw InputError("--checkpoint-interval", "checkpoints need a run folder", "pass -o RUN_DIR");
  if ((s.stop_at_rise || s.from_shared_squeeze) && (s.mode != ClampMode::fixed_force || s.run_dir.empty()))
    throw InputError("--speed", "a shared squeeze needs a clamp force and a run folder",
                     "pass --clamp-force and -o (plantdem pull shares the squeeze of several speeds itself)");
  if (s.resume && !std::filesystem::exists(std::filesystem::path(s.run_dir) / "checkpoint.bin"))
    throw InputError((std::filesystem::path(s.run_dir) / "checkpoint.bin").string(),
                     "is missing: nothing to resume",
                     "run with --checkpoint-interval first, or leave out --resume");
  if (!(s.snapshot_interval >= 0.0) || !std::isfinite(s.snapshot_interval))
    throw InputError("--snapshot-interval",
                     "snapshot interval " + num(s.snapshot_interval) + " s; it must be 0 or positive",
                     "give the simulated time between particle snapshots in s, e.g. 0.005, or 0 for none");
  const PlateSpec& p = s.plates;
  if (!(p.width > 0 && p.height > 0 && p.thickness > 0) || !std::isfinite(p.width + p.height + p.thickness))
    throw InputError("plates", "width, height and thickness must be positive",
                     "paper: 100 x 50 mm plates 5 cm above the soil");
  if (!(p.bottom > 0) || !std::isfinite(p.bottom))
    throw InputError("--plate-height",
                     "plate bottom " + num(p.bottom) + " m above the soil; it must be positive and finite",
                     "paper: 0.05 (the plates 5 cm above the soil)");
  if (!(p.gap >= 0) || !std::isfinite(p.gap))
    throw InputError("--gap", "plate clearance " + num(p.gap) + " m; it must be 0 or positive",
                     "e.g. --gap 0.005 (5 mm on each side)");
  check_plant_model(plant, model_where);
  check_plant_fits(plant, cfg, model_where);
  if (cfg.pull_rayleigh_fraction != 0.0) {
    if (!(cfg.pull_rayleigh_fraction > 0.0 && cfg.pull_rayleigh_fraction <= kMaxRayleighShare))
      throw InputError("--rayleigh-fraction",
                       "is " + num(cfg.pull_rayleigh_fraction) + "; allowed range (0, " + num(kMaxRayleighShare) +
                           "] (a share of the smallest sphere's Rayleigh step)",
                       "e.g. --rayleigh-fraction 0.08, or leave it out for the configuration's " +
                           num(cfg.rayleigh_fraction));
    if (cfg.soil_step)
      throw InputError("--rayleigh-fraction", "cannot be given with --soil-step (which sets the step from the soil)",
                       "choose one of the two");
  }
  if (cfg.soil_step) {
    const double dt = soil_time_step(plant, cfg);
    const auto [t, k] = plant_rayleigh_step(plant);
    if (dt > kMaxRayleighShare * t)
      throw InputError(model_where + ": particles[" + std::to_string(k) + "]",
                       "the soil's step " + num(dt) + " s is " + num(100.0 * dt / t) +
                           " % of this plant sphere's Rayleigh step " + num(t) + " s; allowed at most " +
                           num(100.0 * kMaxRayleighShare) + " %",
                       "pull without --soil-step (the smallest sphere of all then sets the step)");
  }
  const ClampSite site = clamp_site(plant, p);
  if (!site.band.empty()) {
    // The plates start `gap` clear of the petiole section and must start inside the trough's walls
    // (the plant stands at the trough's centre).
    const double half = 0.5 * cfg.trough.length;
    const double widest = std::min(half + site.xmin, half - site.xmax) - p.thickness;
    if (p.gap > widest)
      throw InputError("--gap",
                       "plate clearance " + num(p.gap) + " m; allowed range [0, " + num(std::max(0.0, widest)) +
                           "] m: wider, the plates would start outside the " + cfg.name + " trough's walls",
                       "e.g. --gap 0.005 (5 mm on each side)");
  }
  if (site.band.empty())
    throw InputError("--plate-height",
                     "the plates (" + num(p.bottom * 1e2) + "-" + num((p.bottom + p.height) * 1e2) +
                         " cm above the soil) are above the petioles, whose highest point is " +
                         num(site.top * 1e2) + " cm above the soil",
                     "lower the plates (paper: 5-10 cm) or pull a plant with longer petioles");
  if (s.mode == ClampMode::fixed_force && s.clamp_force > site.reachable)
    throw InputError("--clamp-force",
                     "the plates cannot reach " + num(s.clamp_force) + " N on this plant: the " +
                         "petiole spheres facing them would overlap the plates by more than " +
                         num(kReachOverlap * 100) + " % of their radius (the Hertz law's range) at about " +
                         num(site.reachable) + " N",
                     "give at most " + num(std::floor(site.reachable)) +
                         " N, or use the until-no-slip mode (leave out --clamp-force)");
}

PullResult run_pull(const Model& plant, const SettledBed& bed, const BinConfig& cfg, const PullSpec& spec,
                    const std::string& model_where, const Progress& progress) {
  validate_pull(plant, cfg, spec, model_where);
  Pull pull(plant, bed, cfg, spec, model_where, progress);
  return pull.run();
}

}  // namespace plantdem::pull
