#pragma once
// The clamp-and-pull protocol (paper 2.3.1, 3.2, 3.3) on a settled soil bed.
//
// Rationale.
// - Plates: two steel boxes 100 x 50 mm (y x z; thickness along x an assumption), bottom edge 5 cm above
//   the soil, centred on the petioles in y, starting `gap` clear of the outermost petiole particle on each
//   side. They move only by prescribed velocities (and, in fixed-force mode, the engine's force servo).
// - Phases. approach: the plates close along x at 12 mm/s. until_no_slip mode (paper 3.2): as soon as
//   both plates touch (normal force above `touch_force`), plates and platform rise at the pull speed
//   while the plates keep closing; when the slip ratio eta = V_plate / V_plant (paper eq 27) has fallen to
//   1 (within `eta_tolerance`, over a running window of `eta_window`), the plates stop closing and F_C
//   is the clamp force at that moment. fixed_force mode (paper 3.3): the servo closes the plates at up
//   to 12 mm/s and then holds `clamp_force`; the rise starts once that force is reached. Both modes then
//   pull until the plant is out: the lowest corm point `clearance` above the surface and no soil bond
//   left in the bed (an intact soil-plant bond whose soil sphere is still below the surface); soil spheres
//   still bonded to the lifted corm are carried soil, as the clod a harvested corm brings up. The pull
//   then goes on for `hang_time` so the hanging weight can be read.
// - Sensors, as on the bench (paper 2.2.1): F_L1, F_L2 the z force each plate carries (the two pull-out
//   load cells; the platform's own weight is calibrated out, as the paper's sensors were), F_L their
//   sum, F_C the mean normal (x) force of the two plates, V_plant the mass-weighted mean z velocity of
//   the petiole particles between the plates at the start (the paper's local velocity monitors at the
//   clamp), eta = V_plate / V_plant over the running window (0 before the plates rise; V_plant floored
//   at V_plate / 100 while the plant is still, so eta is finite and at most 100). Forces and velocities
//   are written as means over each sample interval (a load cell's anti-aliasing), positions as values
//   at its end.
// - Bad input is refused before anything runs (validate_pull): speed <= 0, plates above the petioles,
//   a clamp force the plates cannot reach (Hertz force of the petiole spheres facing the plates at an
//   overlap of 10 % of their radius, the law's small-strain range), a plant that does not fit the trough.
// - run.h5 / run.xdmf (when run_dir is set): the writer of `plantdem run` (solver/io/run_output.hpp)
//   with the CSV's channels as sensor series and a snapshot at t = 0, every snapshot_interval and at the
//   end; each particle carries its organ index (the model's PlantParticle::organ; soil: the organ count,
//   named "soil"), the plates are the geometries "plate_left" and "plate_right".
// - Checkpoints (checkpoint_interval): the world (World::save_state), the bond ledger and the protocol's
//   own state (phase, slip-ratio window, sample accumulators, the samples so far, touch / slip-stop /
//   peak / detach times, F_C, the next sample, snapshot and checkpoint times, the output's row and
//   snapshot counts) after a whole step; resume rebuilds the same world from the plant and the bed,
//   loads them, re-applies the plate kinematics of the saved phase, and continues bit-identically.
// - Where the code is: the run phase by phase in pull/pull_run.hpp (class Pull: approach, clamp,
//   stop_closing, the pull, the hang, sampling; checkpoints in pull/pull_checkpoint.cpp), the petiole
//   section the plates grip and the clamp force they can reach in pull/clamp_site.hpp.
#include <string>
#include <vector>

#include "pull/effect_hooks.hpp"
#include "pull/soil_bed.hpp"

namespace plantdem::pull {

enum class ClampMode { until_no_slip, fixed_force };
const char* clamp_mode_name(ClampMode m);  ///< "until_no_slip", "fixed_force" (the measured-data names)

struct PlateSpec {
  double width = 0.100;      ///< m, along y (paper 2.3.1: 100 x 50 mm)
  double height = 0.050;     ///< m, along z
  double thickness = 0.010;  ///< m, along x (assumption: the paper does not give it)
  double bottom = 0.050;     ///< m, bottom edge above the soil surface (paper: clamp at 5-10 cm)
  double gap = 0.005;        ///< m, initial clearance to the petiole on each side (assumption)
};

/// m/s, the fastest pull accepted: ten times the bench's fastest (paper 0.1-0.5 m/s). A corm 7 cm deep
/// comes out at 5 m/s in some 15 ms, three windows of the slip ratio (eta_window, 5 ms) and 15 rows at
/// the default 1 kHz; faster, the clamp's slip ratio cannot settle before the plant is out and the
/// curves hold too few rows to compare with a bench. (The solver itself would go on: at 10^6 m/s the
/// plates cross hundreds of soil radii in one time step, and every contact is missed.)
inline constexpr double kMaxPullSpeed = 5.0;

struct PullSpec {
  double speed = 0.3;             ///< m/s, pull speed (paper 0.1-0.5; at most kMaxPullSpeed)
  ClampMode mode = ClampMode::until_no_slip;
  double clamp_force = 300.0;     ///< N, fixed_force mode (paper 3.3: 300 N)
  double clamp_speed = 0.012;     ///< m/s, plate closing speed (paper 2.3.1: 12 mm/s)
  PlateSpec plates;
  double touch_force = 0.5;       ///< N, a plate touches once its normal force exceeds this
  double eta_tolerance = 0.02;    ///< eta <= 1 + this counts as no slip
  double eta_window = 0.005;      ///< s, running window of the slip ratio
  double servo_gain = 0.0;        ///< m/s per N (0: clamp_speed / (0.25 clamp_force))
  double clearance = 0.0;         ///< m, lowest corm point above the surface that counts as out
  double hang_time = 0.1;         ///< s, pulling after detachment (hanging weight)
  double max_time = 0.0;          ///< s, simulated; 0: derived from the depth and the speed
  double sample_interval = 0.001; ///< s, CSV rows (1000 Hz)
  int threads = 1;                ///< threads of this run's world (0: the cores OpenMP reports; World::set_threads)
  /// Run folder of run.h5 (sensor series and particle snapshots) and run.xdmf; empty: neither written.
  std::string run_dir;
  double snapshot_interval = 0.005;  ///< s, between particle snapshots in run.h5 (0: none)
  /// s, simulated time between checkpoints (run_dir/checkpoint.bin, written atomically; 0: none).
  double checkpoint_interval = 0.0;
  bool resume = false;            ///< continue from run_dir/checkpoint.bin (and run.h5.tmp)
  /// s; > 0: stop with StageError right after the first checkpoint at or after this simulated time, as an
  /// interrupted run would (leaves the checkpoint and run.h5.tmp; used to test resume)
  double interrupt_at = 0.0;
  /// With a clamp force (fixed_force): stop right after the step that starts the rise, with a checkpoint
  /// there, instead of pulling. The approach and the squeeze do not depend on the pull speed, so one
  /// such run serves every speed of a sweep (run_speed_sweep, pull/speed_sweep.hpp).
  bool stop_at_rise = false;
  /// With `resume`: the checkpoint is one that stop_at_rise wrote, at whatever speed; this run pulls at
  /// its own speed from the rise start on.
  bool from_shared_squeeze = false;
  /// s of wall time the shared approach and squeeze took, counted into this run's wall_seconds.
  double shared_wall_s = 0.0;
  /// Candidate effects switched on in this pull (besides any the plant model carries); none by default.
  std::vector<EffectSetting> effects;
};

/// One CSV row.
struct Sample {
  double t = 0.0;          ///< s
  double f_l1 = 0.0, f_l2 = 0.0;  ///< N, z force on the left and right plate (pull resistance positive)
  double f_c = 0.0;        ///< N, mean normal force of the plates
  double eta = 0.0;        ///< V_plate / V_plant
  double v_plate = 0.0;    ///< m/s
  double v_plant = 0.0;    ///< m/s
  double rise = 0.0;       ///< m, plate rise since the start
  double gap = 0.0;        ///< m, distance between the plates' inner faces
  double corm_bottom = 0.0;  ///< m, lowest corm point above (+) or below (-) the soil surface
  int soil_bonds = 0;      ///< intact soil-plant bonds
  int anchoring_bonds = 0; ///< of those, the ones whose soil sphere is still below the surface
};

struct BondTally {
  std::string kind;
  int formed = 0, broken = 0;
};

struct PullResult {
  PullSpec spec;
  std::string config;             ///< "paper" or "quick"
  std::vector<Sample> samples;
  double t_touch = -1.0;          ///< s, both plates touching
  double t_pull_start = -1.0;     ///< s, plates start to rise
  double t_slip_stop = -1.0;      ///< s, eta reached 1 (until_no_slip)
  double f_c_slip_stop = 0.0;     ///< N, F_C at that moment (until_no_slip) or the set force
  double f_l_peak = 0.0, t_peak = 0.0;  ///< N, s: largest sampled F_L
  double t_detach = -1.0;         ///< s, no soil bond left and the corm out (-1: never)
  bool detached = false;
  double f_l_hang = 0.0;          ///< N, mean F_L over the last quarter of the hang time
  double plant_mass = 0.0;        ///< kg
  double carried_soil_mass = 0.0; ///< kg, soil rising with the plant at the end
  int carried_soil = 0;
  double hanging_weight = 0.0;    ///< N, g (plant + carried soil)
  std::vector<BondTally> bonds;
  bool ledger_consistent = true;
  int soil_particles = 0, plant_particles = 0;
  int particles_start = 0, particles_end = 0, particles_outside = 0;  ///< outside: beyond the trough walls or NaN
  double mass_start = 0.0, mass_end = 0.0;  ///< kg, all particles
  double energy_kinetic_end = 0.0, energy_elastic_end = 0.0;  ///< J
  long steps = 0;
  double dt = 0.0, rayleigh = 0.0;  ///< s
  double bond_step = 0.0;           ///< s, critical step of the bonds (World::bond_step)
  double wall_seconds = 0.0;
  bool stopped_at_rise = false;   ///< stop_at_rise: the run stopped at the rise start (checkpoint written)
  double surface = 0.0;           ///< m, soil surface in the trough frame
  std::vector<std::string> notes;
};

/// The quick configuration's protocol change: the plates start 0.5 mm (not 5 mm) from the petiole, so
/// the approach takes 42 ms instead of 0.42 s; the plate speed and everything after are the paper's.
void apply_quick(PullSpec& spec);

/// Throws InputError (option names as `where`) for bad input; nothing runs. `model_where` names the
/// plant file.
void validate_pull(const Model& plant, const BinConfig& cfg, const PullSpec& spec, const std::string& model_where);

/// Runs one pull on the bed. Progress lines go to `progress` (with the estimated time left).
PullResult run_pull(const Model& plant, const SettledBed& bed, const BinConfig& cfg, const PullSpec& spec,
                    const std::string& model_where, const Progress& progress = {});

}  // namespace plantdem::pull
