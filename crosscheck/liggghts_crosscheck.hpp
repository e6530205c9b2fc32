#pragma once
// Cross-check of the pull-out force against a peer engine, LIGGGHTS-PUBLIC 3.8: a settled soil
// bed with a rigid corm (no petioles) pulled up at constant speed, run in plantdem's engine and in
// LIGGGHTS from the same particle positions and the same parameters; the two force curves are compared
// by their peaks and Pearson's r.
//
// Rationale.
// - The corm is a rigid group of spheres under prescribed motion in both engines: held still while the
//   bed relaxes around it, then translated straight up at the pull speed (reached by a short linear
//   ramp). plantdem: prescribed spheres (Motion::prescribed) whose velocity each step lands them on the
//   ramp's displacement; LIGGGHTS: the group is not integrated while held and moves with `fix move
//   variable` (the same displacement and velocity as formulas) during the pull. A prescribed rigid
//   translation needs no multisphere integrator, and it is the same kinematics in both engines, so any
//   difference in the force is the contact model's.
// - Measured force: the z force the soil exerts on the corm, summed over its spheres. LIGGGHTS sums
//   `fz` of the corm group (gravity acts on the soil group only and corm-corm pairs are excluded, so the
//   sum is soil contact only); plantdem sums the corm spheres' total forces and removes their weight
//   (their mutual contacts cancel pairwise in the sum). The curve reported is the pull-out force
//   F = -F_z (soil holding the corm down is positive), averaged over windows of the same steps in both
//   engines (LIGGGHTS `fix ave/time 1 W W`).
// - Contact model: Hertz-Mindlin with EDEM's damping (LIGGGHTS `hertz tangential history`), the same
//   E, nu, e, mu_s per material pair, constant directional torque rolling friction (LIGGGHTS `cdt`),
//   planar steel walls. No cohesion: LIGGGHTS 3.8's `cohesion sjkr` is a force proportional to the
//   contact area (cohesion energy density in J/m^3), not the JKR law plantdem uses for soil
//   (solver/contact/jkr.hpp), so a like-for-like comparison leaves it out; no corm-soil bonds either
//   (LIGGGHTS-PUBLIC has none).
// - Rolling friction conventions differ: plantdem's torque on sphere i is mu_r Fn R_i (EDEM's convention,
//   solver/contact/rolling_cdt.hpp), LIGGGHTS' cdt is mu_r Fn R* with R* = R_i R_j / (R_i + R_j) on both
//   spheres (rolling_model_cdt.h), and mu_r Fn R_i against a wall. The deck therefore gets mu_r (R_s + R_j) / R_j for a pair of a soil
//   sphere of mean radius R_s with a partner of radius R_j (soil-soil: 2 mu_r to within the 5 % width of
//   the radius distribution; soil-corm: every distinct corm sphere radius is its own LIGGGHTS atom type,
//   so R_j is exact), which gives the torque on the soil sphere plantdem applies. What stays different
//   is listed in docs/pull.md (LIGGGHTS drops the torsional part of the rolling torque; its friction cap
//   uses the damped normal force): it matters in a confined bed (the "small" size, docs/pull.md).
// - Same numbers in both: the deck's parameters are read back from the plantdem world's material and
//   interaction table, the time step is the one plantdem picked, and the step counts of the relax, the
//   pull and the averaging window are integers shared by both.
#include <filesystem>
#include <string>
#include <vector>

#include "pull/compact_plant.hpp"
#include "pull/soil_bed.hpp"

namespace plantdem::pull {

/// Soil bed with the corm in place, trough frame (x, y in [0, length] x [0, width], floor z = 0).
struct CrosscheckBed {
  TroughSpec trough;
  std::vector<Vec3> soil_x;    ///< m, soil sphere centres
  std::vector<double> soil_r;  ///< m
  std::vector<Vec3> corm_x;    ///< m, corm sphere centres
  std::vector<double> corm_r;  ///< m
  double surface = 0.0;        ///< m, soil surface height (pull/soil_bed.hpp measure_surface)
  int removed = 0;             ///< soil spheres removed because they overlapped the corm
  std::string source;          ///< where the bed came from (provenance line)
};

struct CrosscheckSpec {
  double speed = 0.3;               ///< m/s, pull speed (> 0)
  double relax_time = 0.02;         ///< s, bed relaxing around the held corm before the pull (>= 0)
  double ramp_time = 0.01;          ///< s, speed ramped linearly from 0 (0: a step to full speed)
  double pull_distance = 0.0;       ///< m; 0: until the corm bottom is one soil diameter above the surface
  double window = 0.005;            ///< s, force averaging window (rounded to whole steps)
  double rayleigh_fraction = 0.10;  ///< time step / Rayleigh step of the smallest soil sphere
  int threads = 1;                  ///< plantdem OpenMP threads
};

/// m, corm rise t s after the pull started: the speed ramps linearly from 0 to spec.speed over
/// spec.ramp_time, then stays constant (a step to full speed would load the soil by an impulse that is
/// the numerics' and not the soil's).
double pull_displacement(const CrosscheckSpec& spec, double t);

/// The compact plant's mother corm alone (no petiole, no bonds): the cross-check's rigid corm.
Model corm_only_plant(const CompactPlantSpec& spec = {});

/// A cross-check size whose bed plantdem settles around the held corm (prepare_bed).
struct CrosscheckSize {
  BinConfig bin;
  CompactPlantSpec corm;
};

/// "quick": the quick bin (quick_bin(): 7.6-8.4 mm spheres, 180 x 180 mm filled 140 mm deep, dt 10 % of
/// the Rayleigh step) around the paper-size corm (64 x 64 x 83 mm, 10 mm cover), about 1,100 spheres.
/// "small": the same spheres and step in a 120 x 120 mm trough filled 100 mm deep around the corm scaled
/// by 0.6 (38.6 x 38.7 x 49.8 mm, 6 mm cover), about 350 spheres: the default test's size.
/// Throws InputError for another name.
CrosscheckSize crosscheck_size(const std::string& name);

/// A bed that plantdem settled around the held corm (prepare_bed with corm_only_plant): the corm spheres
/// where it held them. Nothing is removed: the soil's contacts with the corm are those of the settle.
CrosscheckBed crosscheck_bed(const Model& corm_plant, const SettledBed& bed, const TroughSpec& trough);

/// Inserts the corm into an existing bed (e.g. the peer decks' settled.data): the corm frame's z = 0
/// (the plant frame's soil surface) at `offset`, every soil sphere overlapping a corm sphere removed.
CrosscheckBed insert_corm(const Model& corm_plant, const std::vector<Vec3>& soil_x,
                          const std::vector<double>& soil_r, const TroughSpec& trough, const Vec3& offset,
                          const std::string& source);

/// One engine's pull-out force curve.
struct ForceCurve {
  std::vector<double> t;  ///< s since the pull started, at the centre of each averaging window
  std::vector<double> f;  ///< N, pull-out force -F_z of the soil on the corm, window mean
  double wall_seconds = 0.0;
  long steps = 0;  ///< relax + pull steps
};

/// The shared numbers of one cross-check run (both engines read them).
struct CrosscheckPlan {
  double dt = 0.0;  ///< s
  long relax_steps = 0;
  long pull_steps = 0;  ///< a multiple of window_steps
  long window_steps = 0;
  double skin = 0.0;     ///< m, neighbour skin (half the smallest soil radius)
  double box_top = 0.0;  ///< m, top of the LIGGGHTS box: above the corm at the end of its pull
  // Material and pair parameters of soil 0, steel 1, corm 2 (LIGGGHTS types 1, 2 and 3..).
  double youngs[3]{}, poisson[3]{}, density[3]{};
  double restitution[3][3]{}, friction[3][3]{}, rolling[3][3]{};  ///< plantdem's values
  double soil_radius = 0.0;              ///< m, mean soil radius (rolling conversion)
  std::vector<double> corm_type_radius;  ///< m, radius of LIGGGHTS corm type 3 + k
};

/// LIGGGHTS atom types of the plan: 1 soil, 2 steel (walls), 3.. one per distinct corm sphere radius.
int liggghts_types(const CrosscheckPlan& plan);
/// LIGGGHTS type of the corm sphere of this radius.
int corm_type(const CrosscheckPlan& plan, double radius);
/// The cdt coefficient of LIGGGHTS types a, b (1-based) that gives plantdem's rolling torque on the soil
/// sphere: mu_r (R_s + R_j) / R_j soil-soil (R_j = R_s) and soil-corm (R_j the type's radius), mu_r for
/// walls (both engines use the sphere's radius there).
double liggghts_rolling(const CrosscheckPlan& plan, int a, int b);

/// Builds the plan: plantdem world parameters for this bed and spec. Throws InputError for a bad spec.
CrosscheckPlan crosscheck_plan(const Model& corm_plant, const CrosscheckBed& bed, const CrosscheckSpec& spec);

/// Writes the bed as a LAMMPS `atom_style granular` data file (id type diameter density x y z; type 1
/// soil, 3.. corm by radius), box tall enough for the corm's whole pull. Atomic (temp + rename).
void write_crosscheck_data(const CrosscheckBed& bed, const CrosscheckPlan& plan,
                           const std::filesystem::path& file);

/// The LIGGGHTS deck that reads `data_file` and writes the window-averaged corm force to `force_file`.
std::string liggghts_crosscheck_deck(const CrosscheckBed& bed, const CrosscheckPlan& plan,
                                     const CrosscheckSpec& spec, const std::string& data_file,
                                     const std::string& force_file);

/// Runs the pull in plantdem's engine.
ForceCurve run_plantdem_crosscheck(const Model& corm_plant, const CrosscheckBed& bed,
                                   const CrosscheckPlan& plan, const CrosscheckSpec& spec);

/// Writes data file and deck into `work_dir`, runs `liggghts_exe -in deck` there on one rank and reads
/// the force file. Throws StageError with the log's last lines when LIGGGHTS fails.
ForceCurve run_liggghts_crosscheck(const CrosscheckBed& bed, const CrosscheckPlan& plan,
                                   const CrosscheckSpec& spec, const std::filesystem::path& work_dir,
                                   const std::string& liggghts_exe = "liggghts");

struct CrosscheckResult {
  double peak_plantdem = 0.0, peak_liggghts = 0.0;      ///< N, largest window-mean pull-out force
  double t_peak_plantdem = 0.0, t_peak_liggghts = 0.0;  ///< s since the pull started
  double peak_difference = 0.0;                         ///< |plantdem - liggghts| / liggghts
  double pearson_r = 0.0;                               ///< analysis::pearson on the common time base
  std::size_t samples = 0;
  double t_end = 0.0;  ///< s, end of the common time base
};

/// Resamples the LIGGGHTS curve on plantdem's window times (analysis::resample) inside their overlap,
/// from `t_from` (s since the pull started) until both curves have fallen below 1 % of the larger peak
/// (the corm out of contact), and compares.
CrosscheckResult compare_crosscheck(const ForceCurve& plantdem, const ForceCurve& liggghts,
                                    double t_from = 0.0);

/// True when `exe` is found on PATH (or is an executable path).
bool liggghts_available(const std::string& exe = "liggghts");

}  // namespace plantdem::pull
