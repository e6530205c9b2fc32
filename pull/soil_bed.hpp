#pragma once
// The soil bin (paper 2.3.1): a trough filled with soil spheres around the planted model, settled under
// gravity, saved and reused.
//
// Rationale.
// - Insertion: soil spheres on a jittered cubic lattice (pitch 2.04 r_max) from the floor up, sites
//   closer than a sphere's reach to any plant particle skipped, so nothing overlaps the plant or another
//   sphere. A lattice, not random sequential addition, because it is ~0.42 dense: the column is only a
//   little taller than the bed, the fall is short and the settle quick. Radii and jitter are drawn from
//   one seeded splitmix64 stream: the same inputs give the same bed on every machine.
// - Growing depth: the plant frame's z = 0 is the soil surface (builder/plant.hpp). The surface of a
//   bed is only known after settling, so the plant is held (prescribed, immobile) where the predicted
//   surface will be (solid fraction `packing`); after settling the surface is measured and, if it
//   missed by more than `surface_tolerance` soil diameters, the held plant is moved by the miss at
//   `shift_speed` and the bed settles again. The offset finally used is reported.
// - Settling: the paper's Hertz-Mindlin contacts without the soil's JKR cohesion, plus a viscous
//   background damping that only this stage uses, until the soil's kinetic energy per particle falls
//   below `kinetic_ratio` m g d (m, d: mean soil particle mass and diameter). Cohesion (X5) acts from the
//   start of the pull. Why: a field soil around a grown corm is consolidated, while a cohesive pour
//   keeps the loose structure of its deposition (a cohesive quick bed settled to solid fraction ~0.40,
//   its surface 50 mm above the cohesionless prediction); and a bed that does not depend on X5 can be
//   reused while X5 is calibrated. The damping shortens the settle; it is off in the pull.
// - Surface: the median, over columns two mean diameters wide away from the walls, of the highest
//   sphere top in the column.
// - Reuse: a bed is keyed by a hash of everything that shapes it (plant geometry, materials and
//   contact parameters, trough, soil, settle settings, time-step rule, engine version; not X3-X5, which
//   act only from the pull on); every speed of
//   a call, and every later call with the same inputs, loads it instead of settling again.
// - Quick configuration (tests, first looks): scaling rules in quick_bin() and docs/pull.md.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pull/planting.hpp"
#include "pull/taro_defaults.hpp"

namespace plantdem::pull {

struct TroughSpec {
  double length = 0.300;  ///< m, inner x extent (paper 2.3.1: 300 x 300 x 200 mm)
  double width = 0.300;   ///< m, inner y extent
  double height = 0.200;  ///< m, wall height (the walls are modelled as planes: soil may heap above)
};

struct SoilSpec {
  int count = 37875;        ///< soil spheres (paper 2.3.1); 0: as many as fill the bed to `fill_depth`
  double fill_depth = 0.0;  ///< m, target surface height when count == 0
  double radius_min = 3.8e-3;  ///< m, narrow uniform distribution (the peer decks' 3.8-4.2 mm)
  double radius_max = 4.2e-3;  ///< m
  double moisture = kSoilMoisture;  ///< fraction, sets the soil contact radius (eq 17)
  SoilContact contact{kSoilSurfaceEnergy, kSoilBondStiffness, kSoilBondStrength};
  std::uint64_t seed = 1;   ///< radii and lattice jitter
};

struct SettleSpec {
  double damping = 10.0;         ///< 1/s, background damping F = -c m v while settling only
  double kinetic_ratio = 5e-5;   ///< non-dimensional: settled when KE / (N m g d) falls below it
                                 ///< (rms speed ~ sqrt(2 g d x 5e-5): 3-4 mm/s, 1 % of a pull speed)
  double min_time = 0.05;        ///< s, simulated, before the energy test applies
  double max_time = 4.0;         ///< s, simulated; a bed still moving then is an error
  double check_interval = 0.005; ///< s, simulated, between energy tests
  double packing = 0.55;         ///< solid fraction assumed to predict the surface before settling
  double surface_tolerance = 0.25;  ///< mean soil diameters: surface miss that moves the plant
  double shift_speed = 0.05;     ///< m/s, speed of that move
  int max_shifts = 3;
  /// Rolling friction (paper Table 2) while settling. Off by default: with the engine's constant
  /// directional torque the quick bed still had spheres moving at 0.2-0.5 m/s after 3 s simulated,
  /// and without it settled in 0.5 s; the pull uses Table 2's rolling friction.
  bool rolling_friction = false;
};

/// Sleeping soil in the pull (solver/world_zone.cpp): soil spheres that nothing moving can reach are
/// held until it comes near. Not used while settling.
struct ZoneSpec {
  bool enabled = false;
  double wake_diameters = 3.0;  ///< mean soil diameters: wake distance around the plant, plates, movers
  double wake_speed = 0.02;     ///< m/s: a soil sphere faster than this is a mover
};

/// The largest share of any sphere's Rayleigh step a pull with BinConfig::soil_step may step at: a
/// chosen bound, a little over four times the paper's 4.6 % share. The quick trough at the paper's
/// share is at 13 % and within the spread of two beds (tests/e2e/test_pull_levers.cpp); nothing above
/// it is measured.
inline constexpr double kMaxRayleighShare = 0.2;

struct BinConfig {
  std::string name = "paper";     ///< "paper" or "quick"
  TroughSpec trough;
  SoilSpec soil;
  SettleSpec settle;
  double rayleigh_fraction = 0.046;  ///< time step / Rayleigh step of the smallest sphere (paper: 4.6 %)
  /// The pull's own share of the smallest sphere's Rayleigh step when > 0 (the bed still settles at
  /// rayleigh_fraction, so its key and its grains do not change); 0: rayleigh_fraction. The step stays
  /// within bond_step_fraction of the critical bond step; at most kMaxRayleighShare.
  double pull_rayleigh_fraction = 0.0;
  /// Pull time step / critical step of the bond network, at most (solver/timestep.hpp).
  double bond_step_fraction = dem::kBondStepFraction;
  ZoneSpec zone;                     ///< sleeping soil in the pull (off: every sphere integrated)
  /// Bond substeps in the pull (solver/world_subcycle.cpp): the step is the soil's (rayleigh_fraction),
  /// the bonded plant takes substeps within bond_step_fraction of the critical bond step. Off: the
  /// smaller of the two steps for everything.
  bool subcycle_bonds = false;
  /// The soil sets the pull's step: rayleigh_fraction of the Rayleigh step of the smallest soil sphere,
  /// not of the smallest sphere of all (the plant's), with bond substeps as above (implied). The plant's
  /// spheres then step at a larger share of their own Rayleigh step; a pull refuses more than
  /// kMaxRayleighShare of it.
  bool soil_step = false;
  /// The contact law between bonded particles (dem::BondedContact): beside the bond (EDEM's rule), or
  /// off until the bond breaks.
  dem::BondedContact bonded_contact = dem::BondedContact::parallel;
  std::vector<std::string> scaling;  ///< rules that made this configuration from the paper's
};

/// The paper's bin: 300 x 300 x 200 mm, 37,875 spheres of 3.8-4.2 mm, dt = 4.6 % of the Rayleigh step.
BinConfig paper_bin();
/// The quick bin: spheres twice the paper's radius (8x fewer per volume), a 180 x 180 mm trough filled
/// 140 mm deep, surface energy scaled with the radius (keeps the cohesive stress gamma / R), bond
/// stiffness and strength unchanged (they are per area), dt = 10 % of the Rayleigh step.
BinConfig quick_bin();

/// s, the soil's own step: rayleigh_fraction of the Rayleigh step of the smallest soil sphere. The
/// settling world steps at it, and so does a pull with BinConfig::soil_step.
double soil_time_step(const Model& plant, const BinConfig& cfg);

/// The smallest Rayleigh step of the plant's spheres (s) and the index of that sphere in
/// plant.particles (radius, corrected density, the organ material's moduli).
std::pair<double, int> plant_rayleigh_step(const Model& plant);

struct SettledBed {
  std::string key;                 ///< 16 hex digits: hash of the inputs
  Vec3 plant_offset = Vec3::Zero();  ///< m, plant frame origin (x, y centre; z = soil surface) in the trough
  double surface = 0.0;            ///< m, measured surface height in the trough frame
  std::vector<Vec3> x;             ///< m, soil sphere centres
  std::vector<double> r;           ///< m, soil sphere radii
  double settle_time = 0.0;        ///< s, simulated
  long steps = 0;
  double kinetic_ratio = 0.0;      ///< at the end of settling
  int shifts = 0;                  ///< plant moves to meet the surface
  double wall_seconds = 0.0;       ///< s, wall time of the settle (of the run that made it)
  bool from_cache = false;
  std::filesystem::path file;      ///< where it is stored
};

using Progress = std::function<void(const std::string&)>;

/// Throws InputError(where, ...) when the plant does not fit the trough: below-surface parts closer
/// than two soil diameters to a wall or to the floor, or any part outside the walls' planes.
void check_plant_fits(const Model& plant, const BinConfig& cfg, const std::string& where);

/// The number of soil spheres of this configuration for this plant (resolves count == 0).
int soil_count(const Model& plant, const BinConfig& cfg);

/// Hash of the inputs that shape the bed.
std::string bed_key(const Model& plant, const BinConfig& cfg);

/// Loads the bed of these inputs from `cache_dir`, or generates, settles and stores it there, on
/// `threads` threads of the settling world (0: the cores OpenMP reports; World::set_threads).
SettledBed prepare_bed(const Model& plant, const BinConfig& cfg, const std::filesystem::path& cache_dir,
                       const std::string& where, const Progress& progress = {}, int threads = 1);

/// Median over columns of the highest sphere top, m (see the file comment).
double measure_surface(const std::vector<Vec3>& x, const std::vector<double>& r, const TroughSpec& trough);

/// The default cache folder: $PLANTDEM_CACHE, else $XDG_CACHE_HOME/plantdem/beds, else
/// $HOME/.cache/plantdem/beds, else ./plantdem-beds.
std::filesystem::path default_bed_cache();

/// Soil contact radius (eq 17) of a sphere of radius r, m.
double soil_contact_radius(const Model& plant, const SoilSpec& soil, double r);

/// The trough's floor and four side walls as planes of material `steel` (paper 2.3.1: open top).
void add_trough_walls(dem::World& w, const TroughSpec& t, int steel);

}  // namespace plantdem::pull
