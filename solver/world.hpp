#pragma once
// The DEM world: particles, clumps, geometries, bonds, and one time step.
//
// Rationale.
// - Integration: velocity Verlet (kick-drift-kick). Spheres rotate with their scalar inertia 2/5 m r^2;
//   clumps carry their angular momentum in space and rotate by the symplectic DLM splitting
//   (solver/rigid_body.hpp), so free rotation keeps |L| to round-off and its energy error bounded.
// - Forces: a half pair list with contact histories (solver/neighbor.hpp). Each pair is evaluated once.
//   Its side for i is summed into i's row sum in list order; its side for j is scattered into j's sum
//   by the one thread whose chunk of rows holds all of j's pairs, or, for the thin layer of particles
//   whose pairs span two chunks, stored in the pair's slot and gathered after the loop. Either way j's
//   side is formed from zero in ascending pair order and then added to the row sum, followed by the
//   wall contacts and the bonds. Clumps sum their members in member order. Nothing is summed in an
//   order that depends on threads: the state hash is the same at any thread count
//   (tests/validation/test_determinism.cpp).
// - The force pass (compute_forces) runs in that order, one private method per part: particle pairs
//   (world_pairs.cpp), bonds (world_bonds.cpp), then per particle its pairs' sides, walls and meshes,
//   bonds and body forces, then clumps and the geometries' sensors (world_forces.cpp).
// - Threads are a setting of the world (set_threads), passed to each parallel loop; the engine never
//   changes OpenMP's global state, so two worlds in one process may run at different counts.
// - The contact loop first screens each block of 128 listed pairs without a branch (whether a listed
//   pair touches is close to a coin toss), then runs the contact law on the pairs that may touch
//   (bench/README.md has the measurements).
// - A bond acts in addition to the pair's contact law (WorldSettings::bonded_contact, parallel by
//   default): the contact law acts wherever the physical spheres overlap, bonded or not, and goes on
//   unchanged when the bond breaks. A pair bonded while its spheres overlap (a built plant's
//   neighbours) measures its contact from that overlap (ContactHistory::rest_overlap). With
//   BondedContact::none a bonded pair feels its bond only, and the contact law starts at breakage.
// - Safety: the step is the smaller of a fraction of the Rayleigh step of the smallest sphere and
//   kBondStepFraction of the critical bond step (the bond network's stiffest mode against the masses and
//   inertias of the bodies it joins, clumps as wholes; solver/timestep.hpp). A user step above the
//   Rayleigh step or the critical bond step is refused unless forced, naming the bond and the particle;
//   so is a step that bonds formed at bond_formation_time would make unstable. A NaN or an overlap
//   beyond a fraction (default half) of a radius stops the run with a BlowUpError naming the particle,
//   the step and the likely cause.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "solver/contact/geometry.hpp"
#include "solver/contact/parallel_bond.hpp"
#include "solver/error.hpp"
#include "solver/geometry.hpp"
#include "solver/materials.hpp"
#include "solver/model.hpp"
#include "solver/neighbor.hpp"
#include "solver/particles.hpp"
#include "solver/timestep.hpp"

namespace plantdem::dem {

/// The run became unphysical; the message names the particle, the step and the likely cause.
class BlowUpError : public StageError {
 public:
  BlowUpError(const std::string& why, int particle, long step)
      : StageError("solver", why), particle_(particle), step_(step) {}
  int particle() const { return particle_; }
  long step() const { return step_; }

 private:
  int particle_;
  long step_;
};

/// Soil that nothing moving can reach sleeps: it is neither integrated nor given forces, and pairs of
/// two sleeping spheres are not evaluated (see world_zone.cpp for the rule and its limits).
struct ActiveZone {
  std::vector<int> materials;  ///< free spheres of these materials may sleep; empty: the zone is off
  double wake_distance = 0.0;  ///< m, gap: a sleepy sphere this close to a source is awake
  double wake_speed = 0.0;     ///< m/s: a sleepy sphere faster than this (|v| or r |w|) is a source
  bool enabled() const { return !materials.empty(); }
};

/// What a bonded pair's contact law does while the bond holds.
enum class BondedContact {
  /// It acts as on any pair, in addition to the bond (EDEM's bonding model adds its bond loads to the
  /// base contact model; Potyondy & Cundall's parallel bond acts beside the contact): two bonded spheres
  /// pressed together resist as a contact does, and a bond formed between touching spheres leaves their
  /// contact as it was.
  parallel,
  /// It is off until the bond breaks: a bonded pair feels its bond only, however far the spheres
  /// interpenetrate, and at breakage the contact law starts at the overlap they have then.
  none,
};

/// How a bond's two particles were brought together, for where the contact beside it starts.
enum class BondStart {
  /// Placed where they are (a built plant): the pair's contact is unloaded at the overlap they have at
  /// initialize() and acts only beyond it.
  placed,
  /// Touching as a contact does (soil settled on a plant, bonds formed at bond_formation_time): the
  /// pair's contact carries on as if there were no bond.
  in_contact,
};

struct WorldSettings {
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  ///< m/s^2
  double skin = 0.0;               ///< m, Verlet skin; <= 0 picks half the smallest radius
  double time_step = 0.0;          ///< s; <= 0 picks min(rayleigh_fraction x Rayleigh, bond_step_fraction x bond step)
  double rayleigh_fraction = 0.046;  ///< non-dimensional, in (0, 1]
  double bond_step_fraction = kBondStepFraction;  ///< non-dimensional, in (0, 1): of the critical bond step
  bool force_time_step = false;    ///< accept a time_step above the Rayleigh or the critical bond step
  double global_damping = 0.0;     ///< 1/s, viscous background damping F = -c m v (0: none)
  double max_overlap_fraction = 0.5;  ///< non-dimensional: blow-up when an overlap exceeds this x radius
  std::optional<double> bond_formation_time;  ///< s: form bonds where contact radii overlap, once
  bool track_energy = true;        ///< compute the elastic energy in the force pass
                                   ///< (pairs of two sleeping spheres are not counted)
  ActiveZone active_zone;          ///< off unless materials are named
  /// Multiple time stepping (world_subcycle.cpp): the bonds and the bodies they join take substeps of
  /// at most bond_step_fraction x the critical bond step and rayleigh_fraction x the Rayleigh step of
  /// the smallest sphere (the step they would have alone), within each step, which the contacts set
  /// (rayleigh_fraction x the Rayleigh step, or time_step). Off: one step for everything.
  bool subcycle_bonds = false;
  BondedContact bonded_contact = BondedContact::parallel;  ///< the contact law between bonded particles
};

struct SphereDef {
  int material = 0;                      ///< material id
  double radius = 0.0;                   ///< m
  Vec3 position = Vec3::Zero();          ///< m
  Vec3 velocity = Vec3::Zero();          ///< m/s
  Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
  std::optional<double> contact_radius;  ///< m, >= radius (default: radius)
  Motion motion = Motion::free;
  Vec3 external_force = Vec3::Zero();    ///< N
};

struct ClumpDef {
  ClumpTemplate shape;                    ///< body-frame spheres and mass properties (solver/model.hpp)
  int material = 0;                       ///< material id of the member spheres
  Vec3 position = Vec3::Zero();           ///< m, centre of mass
  Quat orientation = Quat::Identity();    ///< template frame to space
  Vec3 velocity = Vec3::Zero();           ///< m/s
  Vec3 angular_velocity = Vec3::Zero();   ///< rad/s, in space
  std::optional<double> contact_radius_scale;  ///< contact radius / radius of the members (default 1)
};

struct Energies {
  double kinetic_translational = 0.0;  ///< J
  double kinetic_rotational = 0.0;     ///< J
  double elastic_contact = 0.0;        ///< J, normal and tangential springs of the contacts
  double elastic_bond = 0.0;           ///< J
  double gravitational = 0.0;          ///< J, -m g . x (zero at the origin)
  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double elastic() const { return elastic_contact + elastic_bond; }
  double total() const { return kinetic() + elastic() + gravitational; }
};

struct BondCounts {
  int intact = 0;
  int broken = 0;
};

class World {
 public:
  explicit World(const WorldSettings& settings = {});

  InteractionTable& interactions() { return table_; }
  const InteractionTable& interactions() const { return table_; }
  int add_material(const Material& m) { return table_.add_material(m); }

  int add_sphere(const SphereDef& s);      ///< particle index
  int add_clump(const ClumpDef& c);        ///< body index
  int add_geometry(const GeometryDef& g);  ///< geometry index
  /// An explicit bond between particles i and j (validated in initialize()). Needs bond parameters
  /// for the pair's materials. `start` says where the contact beside it starts (BondStart).
  void add_bond(int i, int j, BondStart start = BondStart::placed);

  /// Threads of the parallel loops (as a worker count): 0, the default, takes as many as OpenMP
  /// reports (omp_get_max_threads(), which OMP_NUM_THREADS sets); n > 0 takes n. May be set at any
  /// time, also between steps; the results are the same bits at any count. The global OpenMP state
  /// is never changed. Throws InputError for n < 0.
  void set_threads(int n);
  /// Sets WorldSettings::active_zone before initialize() (material ids are known only once the
  /// materials are added). Throws InputError for a negative or non-finite distance or speed, an unknown
  /// material, or a world already initialised.
  void set_active_zone(const ActiveZone& zone);
  /// The thread count the parallel loops use now (the setting resolved).
  int threads() const;

  /// Validates the set-up (InputError naming what is wrong), picks the time step, builds the lists
  /// and computes the initial forces. Call once before step().
  void initialize();
  void step();
  void run_steps(long n);
  /// Runs until time() >= t_end.
  void run_until(double t_end);

  double time() const { return time_; }
  long step_count() const { return steps_; }
  double dt() const { return dt_; }
  /// Bond substeps per step (1 unless WorldSettings::subcycle_bonds and the bonds need a smaller step).
  int substeps() const { return substeps_; }
  double rayleigh_step() const { return rayleigh_; }
  /// Critical step of the intact bonds, s (1e300 without bonds): 2 / omega_max of the bond network
  /// (power-iteration estimate, solver/timestep.hpp).
  double bond_step() const { return bond_step_; }
  /// The stiffest bond of the body with the largest per-body bound, and its particle (-1 without bonds).
  int bond_step_bond() const { return bond_step_bond_; }
  int bond_step_particle() const { return bond_step_particle_; }
  double skin() const { return skin_; }
  /// The neighbour list's reach beyond touching (skin plus any cohesive reach), m, and the list itself.
  double list_margin() const { return margin_; }
  const PairList& pair_list() const { return pairs_; }
  long rebuild_count() const { return rebuilds_; }
  const WorldSettings& settings() const { return settings_; }

  const Particles& particles() const { return p_; }
  const Bodies& bodies() const { return b_; }
  const std::vector<Geometry>& geometries() const { return geoms_; }

  // Extension points: what a caller may change between steps to add physics the engine does not
  // know (a velocity-dependent friction, a viscoelastic element, capillary bridges, a plate it
  // drives). Each takes effect from the next step on. save_state keeps the particles' values and the
  // geometries' positions and velocities (they are state), not a geometry's definition, a pair
  // friction or a geometry load: a caller that resumes a checkpoint sets those again.

  /// The particles' state, to drive particles and load them: velocities (a prescribed particle keeps
  /// the velocity it is given; a free one is given a start), and `f_ext`, a force added to the
  /// particle in every force pass and kept as set. A moved particle is seen by the next step's list
  /// check. Change values only: adding or removing entries breaks the world. Costs nothing.
  Particles& particles_mutable() { return p_; }
  /// The geometries, to move them or change their kinematics between steps (position, velocity
  /// profile, servo). Change values only, as for particles_mutable(). Costs nothing.
  std::vector<Geometry>& geometries_mutable() { return geoms_; }
  /// Static friction of the material pair (a, b) from the next step on. Throws InputError for an
  /// unknown material or a negative or non-finite friction. An unchanged value costs nothing; a new
  /// one rebuilds the pair table's constants (materials squared, no per-particle work).
  void set_pair_friction(int a, int b, double mu_s);
  /// Force added to geometry g's sensed force (Geometry::force, which servos read) in every force pass
  /// from the next step on, N: the reaction of a force a caller puts on particles through `f_ext` on
  /// the geometry's behalf, so that the geometry's sensor and servo see it. Zero unless set; stays as
  /// set until set again. Throws InputError for an unknown geometry. One vector add per geometry and
  /// pass once used.
  void set_geometry_load(int g, const Vec3& f);

  Energies energies() const;
  BondCounts bond_counts() const;
  int contact_count() const;  ///< sphere-sphere contacts of the last force pass
  /// Spheres asleep now (WorldSettings::active_zone; 0 when the zone is off).
  int asleep_count() const;
  /// Whether particle i is asleep now.
  bool asleep(int i) const { return !asleep_.empty() && asleep_[static_cast<size_t>(i)] != 0; }
  int bond_count_total() const { return static_cast<int>(bond_i_.size()); }
  /// Forms bonds now between every bondable pair whose contact radii overlap.
  int form_bonds();
  /// 64-bit FNV-1a hash of the dynamic state (positions, velocities, orientations, histories).
  std::uint64_t state_hash() const;
  /// Heap bytes held by the engine's arrays and its geometries' triangle meshes (each once).
  size_t memory_bytes() const;

  /// Bonds: particles i < j of each bond and whether it broke (0 intact, 1 broken), in bond order.
  const std::vector<int>& bond_i() const { return bond_i_; }
  const std::vector<int>& bond_j() const { return bond_j_; }
  const std::vector<unsigned char>& bond_broken() const { return bond_broken_; }

  /// Checkpoint (solver/world_state.cpp): every dynamic member, binary and versioned, so that a world
  /// built from the same set-up and initialised, then given load_state(), continues bit-identically.
  /// load_state() throws InputError for another version, another set-up or a truncated stream.
  static constexpr std::uint32_t kStateVersion = 3;
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);

 private:
  void rebuild_lists();
  /// The active zone (world_zone.cpp): which sleepy spheres sleep until the next list build.
  void update_zone();
  void index_awake();  // awake_ from asleep_
  /// The particles the per-particle loops visit: all of them without an active zone, else the awake
  /// ones; q-th of them.
  int visited_count() const { return asleep_.empty() ? p_.size() : static_cast<int>(awake_.size()); }
  int visited(int q) const { return asleep_.empty() ? q : awake_[static_cast<size_t>(q)]; }
  /// Throws InputError for a zone with a negative or non-finite distance or speed, or an unknown material.
  void check_zone(const ActiveZone& zone) const;
  /// @param dt history increment (tangential springs, bonds), s: the step, or 0 for the initial state
  void compute_forces(double dt);

  // The force pass, in its order (world_pairs.cpp, world_bonds.cpp, world_forces.cpp). The phases
  // that find an unphysical particle return the lowest such index (INT_MAX: none). The per-pair and
  // per-particle steps are inline, defined in their one caller's file: they run in the hot loops.
  /// Splits the rows of pairs_ into `threads` chunks of about equal pair count, marks the particles
  /// whose j-side pairs span chunks (mixed_) and records each pair's row (owner_).
  void split_rows(int threads);
  /// 1. Sphere-sphere contacts: each row's own side into f_row_ / t_row_, j's side scattered into
  ///    acc_f_ / acc_t_ or stored in the pair's slot.
  int pair_forces(double dt);
  /// The contact law on listed pair k (i = owner, j = neighbour) that may touch.
  inline void pair_contact(int k, double dt, int& bad);
  /// The contact law on pair k: false if it does not touch (active_[k] cleared); else the force on i,
  /// the torques on i and j, and its elastic energy when `energy`.
  inline bool pair_law(int k, double dt, bool energy, int& bad, Vec3& fij, Vec3& ti, Vec3& tj, double& e);
  /// Subcycled: the contacts between two fast particles (ff_pairs_), in pair order, into ffc_f_ /
  /// ffc_t_; their energy into e_ff_ when `energy_now`. The substeps run them; pair_forces skips them.
  int fast_pair_forces(double ds, bool energy_now);
  /// split_rows if the work split is not that of the present list and thread count.
  void ensure_split();
  /// 2. Bonds: loads, breakage and its bookkeeping, the per-particle bond index; their elastic energy
  /// too unless `energy_now` is false (substeps before the last: the energy is read at a step's end).
  void bond_forces(double dt, bool energy_now = true);
  /// 3. Per particle: its pairs' sides, walls and meshes, bonds, external load, gravity, damping.
  int particle_totals(double dt);
  /// Particle i's j-side sum (scattered, or gathered from the slots when mixed) plus its row.
  inline void pair_sides(int i, Vec3& f, Vec3& t);
  /// Particle i's contacts with the geometries near it, added to f and t; returns their elastic energy.
  inline double wall_contacts(int i, double dt, Vec3& f, Vec3& t, int& bad);
  /// The loads of particle i's intact bonds, added to f and t.
  inline void bond_loads(int i, Vec3& f, Vec3& t) const;
  /// 4. Clumps: their members' forces in member order, gravity, damping.
  void clump_forces();
  /// 5. The geometries' sensed forces and torques, in wall-candidate order, plus set_geometry_load().
  /// Subcycled, the wall contacts of fast particles count as the mean over the step's substeps
  /// (fast_sensor_f_, fast_sensor_t_): the impulse they gave the geometry, over dt.
  void sensor_forces();

  void kick(double h);
  void drift();
  /// The geometries' motion over dt (prescribed velocity at the step's start plus the servo's correction).
  void move_geometries(double dt);
  /// After the drift: bond formation, the list check, the clock, the forces, the closing half kick.
  void finish_step();
  /// substeps_ from dt_ and the bond step (1 unless subcycling and the bonds need it).
  void set_substeps();
  // Multiple time stepping (world_subcycle.cpp).
  /// One step: slow half kick, substeps of the bonded bodies under their bond loads, the drift of the
  /// rest, the slow forces, slow half kick.
  void step_subcycled();
  /// The particles and clumps the bonds join (fast_, fast_body_), set from the bonds.
  void mark_fast();
  /// The fast loads (bonds, the wall contacts of the bonded particles over the substep ds, and their
  /// contacts with each other from fast_pair_forces) of the fast particles and clumps into fb_, tb_ /
  /// bfb_, btb_; returns the lowest unphysical particle.
  int fast_totals(double ds);
  /// Adds `weight` x the geometry forces and torques of the fast particles' wall contacts, as they are
  /// now, to fast_sensor_f_, fast_sensor_t_.
  void add_fast_sensor(double weight);
  /// A clump's drift: centre of mass and the symplectic free rotation (solver/rigid_body.hpp).
  static void drift_body(Bodies& b, int k, double dt);
  /// A clump's members: positions (when asked) and velocities from the body's state.
  static void place_members(const Bodies& b, int k, bool positions, Particles& p);
  void kick_fast(double h);
  void drift_fast(double dt);
  void drift_slow();
  void update_members(bool positions);
  void check_blow_up();
  std::string describe(int i) const;
  void append_bond(int i, int j, const PairParams& pp);
  /// The body particle i moves with, as the bond step sees it; node: particle index, or size() + clump.
  struct BondEndInfo {
    BondEnd end;
    int node = -1;
    bool moves = false;
  };
  BondEndInfo bond_end(int i) const;
  void update_bond_step();
  /// Throws InputError (at `where`) when dt_ is above the critical bond step and the step is not forced.
  void check_bond_step(const std::string& where) const;
  /// The list of dynamic members save_state/load_state visit (world_state.cpp): a new member is one line.
  template <class Self, class Archive>
  static void state_fields(Self& self, Archive& ar);

  // Set-up and settings.
  WorldSettings settings_;
  int threads_ = 0;  // set_threads(); not part of the state
  InteractionTable table_;
  Particles p_;
  Vec3 gravity_;

  // Particle pairs: the half list and its per-pair slots.
  PairList pairs_;
  std::vector<ContactHistory> hist_;
  std::vector<unsigned char> active_;
  std::vector<unsigned char> bonded_;
  /// Force on i and torque on j of one pair, packed so the gather of a mixed j reads one record per pair; the
  /// pairs of row i (i's own side) are summed in the contact loop into f_row_ and t_row_.
  struct PairSlot {
    Vec3 f, tj;
  };
  std::vector<PairSlot> slot_;
  std::vector<Vec3> f_row_, t_row_;
  // The contact loop's work split (split_rows): rows in contiguous chunks, one per thread. A particle
  // whose j-side pairs all lie in one chunk gets them scattered into acc_f_ / acc_t_ by that chunk's
  // thread; the others (mixed_, a thin layer at each chunk boundary) gather their slots. Derived from
  // pairs_ and the thread count, so not checkpointed (split_threads_ = 0: recompute).
  int split_threads_ = 0;
  std::vector<int> split_;
  std::vector<unsigned char> mixed_;
  std::vector<Vec3> acc_f_, acc_t_;
  std::vector<int> owner_;  // the row (i) of each pair, for the contact loop's flat screen
  // The active zone: asleep_ per particle (state, set at each list build), and, derived in split_rows,
  // the pairs with an awake end (live_, ascending) and each row's first entry in it (lstart_).
  std::vector<unsigned char> asleep_;
  std::vector<unsigned char> sleepy_;  // per particle: may sleep (material, free, not in a clump)
  std::vector<int> live_, lstart_;
  // The awake particles, ascending (derived from asleep_ in index_awake), which the per-particle loops
  // (kick, drift, the totals, the list check) visit instead of all; in split_rows, the rows with a live
  // pair (live_rows_, whose sums are cleared each pass) and the sleeping spheres at an end of a live pair
  // (border_, whose scattered sums are). A sleeping sphere is visited by none of them: its force, torque
  // and sums are cleared once, when the split is made, and nothing writes them until it wakes.
  std::vector<int> awake_, live_rows_, border_;
  // Subcycled: the pairs of two fast particles (ascending; derived in split_rows), which the substeps
  // evaluate, and their loads per particle and energy.
  std::vector<int> ff_pairs_;
  std::vector<Vec3> ffc_f_, ffc_t_;
  double e_ff_ = 0.0;
  // Multiple time stepping: the substep count, which particles and clumps are bonded (fast), and their
  // bond loads (particles: fb_, tb_; clumps: bfb_, btb_), kept apart from the slow forces in p_.f, b_.f.
  int substeps_ = 1;
  std::vector<unsigned char> fast_, fast_body_;
  std::vector<Vec3> fb_, tb_, bfb_, btb_;
  std::vector<int> fast_list_;                       // the fast particles, ascending
  std::vector<Vec3> fast_sensor_f_, fast_sensor_t_;  // per geometry: this step's mean over substeps
  std::vector<double> e_row_;
  std::vector<Vec3> x_build_;

  // Walls and meshes: the geometries, and their candidates in rows by particle.
  std::vector<Geometry> geoms_;
  std::vector<int> wstart_;
  std::vector<int> wgeom_;
  std::vector<ContactHistory> whist_;
  std::vector<unsigned char> wactive_;
  std::vector<Vec3> wforce_, wpoint_, wroll_;
  std::vector<double> e_wall_;

  // Bonds. Before initialize(), bond_i_ and bond_j_ hold the bonds added and start_ how each began.
  std::vector<int> bond_i_, bond_j_;
  std::vector<BondStart> start_;
  std::vector<BondSection> bond_sec_;
  std::vector<BondParams> bond_par_;
  std::vector<BondLoad> bond_load_;
  std::vector<unsigned char> bond_broken_;
  std::vector<Vec3> bf_, bti_, btj_;
  std::vector<double> e_bond_;
  std::vector<double> bond_share_;  // r_i / (r_i + r_j) of each bond (bond_forces)
  std::vector<int> pbond_start_, pbond_;  // bonds of each particle
  std::vector<std::vector<int>> partners_;
  bool bonds_formed_ = false;

  // Clumps.
  Bodies b_;

  // Sensors: the loads callers add to the geometries' sensed forces (set_geometry_load(); empty
  // unless used).
  std::vector<Vec3> geom_load_;

  // The step: its size, the clock, the blow-up check.
  double dt_ = 0.0, rayleigh_ = 0.0, skin_ = 0.0, margin_ = 0.0, time_ = 0.0;
  double bond_step_ = 1e300;
  int bond_step_bond_ = -1, bond_step_particle_ = -1;
  long steps_ = 0, rebuilds_ = 0;
  bool initialized_ = false;
  int bad_particle_ = -1;
};

}  // namespace plantdem::dem
