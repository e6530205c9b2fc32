#pragma once
// A scenario: everything `plantdem run` needs, as typed structs with SI units. The TOML file maps onto
// these (scenario_toml.cpp is the only code that knows the format; docs/scenario-format.md documents
// it); build_world() validates every field once and turns the spec into a World. Field paths in
// errors ("materials[1].poisson_ratio") are the TOML keys, so a user finds the line to fix.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "solver/world.hpp"

namespace plantdem::scenario {

using dem::Vec3;

struct SimulationSpec {
  double duration = 0.0;             ///< s, simulated time (> 0)
  double save_interval = 0.0;        ///< s, CSV row interval (> 0; default duration / 100)
  double snapshot_interval = 0.0;    ///< s, particle snapshots in run.h5 (>= 0, 0: none; default duration / 20)
  dem::WorldSettings world;          ///< gravity, skin, time step, damping, bond formation time
  int threads = 0;                   ///< World::set_threads (0: as many as OpenMP reports)
};

struct InteractionSpec {
  std::string material_a, material_b;  ///< material names (a pair, order irrelevant)
  dem::InteractionParams params;
  std::string where;                   ///< "interactions[2]" for errors
};

struct SphereSpec {
  std::string material;
  double radius = 0.0;                 ///< m
  Vec3 position = Vec3::Zero();        ///< m
  Vec3 velocity = Vec3::Zero();        ///< m/s
  Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
  std::optional<double> contact_radius;  ///< m
  bool prescribed = false;             ///< moves at its set velocity regardless of forces
  Vec3 external_force = Vec3::Zero();  ///< N
  std::string where;
};

/// Simple cubic lattice of equal spheres filling a box.
struct BlockFillSpec {
  std::string material;
  double radius = 0.0;            ///< m
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< m, box corners (sphere centres stay r inside)
  double spacing = 0.0;           ///< m, centre distance (default 2.02 r)
  Vec3 velocity = Vec3::Zero();   ///< m/s
  std::optional<double> contact_radius_scale;  ///< contact radius / radius
  std::string where;
};

/// Non-overlapping random spheres, radius uniform in [radius_min, radius_max] (deterministic by seed).
struct RandomFillSpec {
  std::string material;
  int count = 0;
  double radius_min = 0.0, radius_max = 0.0;  ///< m
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< m
  unsigned long long seed = 1;
  std::optional<double> contact_radius_scale;
  std::string where;
};

/// Spheres from a LAMMPS/LIGGGHTS `atom_style granular` data file (id type diameter density x y z),
/// e.g. a settled bed shared with the peer engines.
struct ParticleFileSpec {
  std::filesystem::path path;
  std::string material;
  bool sort_spatially = true;  ///< reorder by cell (cache locality); the file order is not kept
  std::optional<double> contact_radius_scale;
  std::string where;
};

struct ClumpSpec {
  std::string template_name;
  std::string material;               ///< default: the template's material
  Vec3 position = Vec3::Zero();        ///< m
  dem::Quat orientation = dem::Quat::Identity();  ///< template frame to space
  Vec3 velocity = Vec3::Zero();        ///< m/s
  Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
  std::optional<double> contact_radius_scale;
  std::string where;
};

struct BondSpec {
  int i = -1, j = -1;  ///< particle indices in creation order (explicit spheres first, then fills...)
  std::string where;
};

/// The triangles of a `type = "mesh"` geometry: an STL file or inline vertices and triangles, both in
/// the file's unit and frame; build_world() scales, rotates and validates them. The file's origin is
/// placed at the geometry's `position` (its reference point).
struct MeshSpec {
  std::filesystem::path file;                    ///< STL (ASCII or binary); empty: inline
  std::vector<Vec3> vertices;                    ///< inline, file unit
  std::vector<std::array<int, 3>> triangles;     ///< inline, 0-based vertex indices
  double scale = 1.0;                            ///< m per file unit (0.001 for a file in mm)
  dem::Quat orientation = dem::Quat::Identity(); ///< file frame to space, about the file's origin
};

struct GeometrySpec {
  dem::GeometryDef def;
  std::string material;
  std::string where;
  std::optional<MeshSpec> mesh;  ///< type = "mesh"
};

/// Relative velocity monitor (paper eq 27): eta = (v_geometry . axis) / (mean velocity of a group . axis).
struct VelocityMonitorSpec {
  std::string name;
  std::string geometry;
  std::string group_material;  ///< the group: every particle of this material (mass-weighted mean)
  Vec3 axis = Vec3::UnitZ();
  std::string where;
};

struct ScenarioSpec {
  std::filesystem::path source;  ///< the scenario file (relative paths resolve against its folder)
  SimulationSpec simulation;
  std::vector<Material> materials;
  std::vector<InteractionSpec> interactions;
  std::optional<dem::InteractionParams> default_interaction;
  std::vector<std::filesystem::path> model_files;  ///< model files whose clump templates are usable
  std::vector<ClumpTemplate> templates;            ///< inline templates
  std::vector<SphereSpec> spheres;
  std::vector<BlockFillSpec> blocks;
  std::vector<RandomFillSpec> random_fills;
  std::vector<ParticleFileSpec> particle_files;
  std::vector<ClumpSpec> clumps;
  std::vector<BondSpec> bonds;
  std::vector<GeometrySpec> geometries;
  std::vector<VelocityMonitorSpec> velocity_monitors;
};

/// Parses a scenario TOML file; InputError names the file, the key and the allowed values.
ScenarioSpec parse_scenario_file(const std::filesystem::path& file);
/// Parses scenario text (for tests); `source` names it in errors and anchors relative paths.
ScenarioSpec parse_scenario_text(const std::string& text, const std::filesystem::path& source);

/// Validates the spec and builds an initialised World (time step chosen, lists built, forces known).
/// Throws InputError naming the field and the allowed range; builds nothing on error.
dem::World build_world(const ScenarioSpec& spec);

/// One sensor channel: a CSV column with its last and extreme values.
struct SensorSummary {
  std::string name;  ///< column name, unit in the name
  double last = 0.0, max = 0.0, min = 0.0;
  double peak() const { return std::abs(max) >= std::abs(min) ? max : min; }
};

struct RunSummary {
  double final_time = 0.0;   ///< s
  long steps = 0;
  int particles = 0;
  int bodies = 0;
  double time_step = 0.0;     ///< s
  double rayleigh_step = 0.0; ///< s
  dem::Energies energies;
  dem::BondCounts bonds;
  std::vector<SensorSummary> sensors;
  double wall_seconds = 0.0;  ///< s, wall-clock time of the stepping
  long snapshots = 0;         ///< snapshots in run.h5
  long checkpoints = 0;       ///< checkpoints written by this invocation
  bool resumed = false;       ///< continued from RUN_DIR/checkpoint.bin
  std::uint64_t state_hash = 0;  ///< dem::World::state_hash() of the final state
  const SensorSummary* find(const std::string& name) const {
    for (const auto& s : sensors)
      if (s.name == name) return &s;
    return nullptr;
  }
};

/// Checkpoint and restart of a run (docs/scenario-format.md, "Checkpoint and resume").
struct RunOptions {
  /// s of simulated time between checkpoints (run_dir/checkpoint.bin, replaced atomically; one more
  /// at the end of the run); 0: none.
  double checkpoint_interval = 0.0;
  /// Continue from run_dir/checkpoint.bin: the world continues bit-identically (at the same thread
  /// count), sensors.csv and run.h5 are trimmed back to the checkpoint and continued.
  bool resume = false;
};

/// Runs the scenario: sensors sampled every step; a CSV row (run_dir/sensors.csv) and a row of the
/// run.h5 time series every save interval, a particle snapshot in run.h5 every snapshot interval, and
/// run.xdmf at the end. An empty run_dir writes nothing. The world is returned through `world_out` if
/// given.
RunSummary run_scenario(const ScenarioSpec& spec, const std::filesystem::path& run_dir,
                        dem::World* world_out = nullptr);
RunSummary run_scenario(const ScenarioSpec& spec, const std::filesystem::path& run_dir, const RunOptions& options,
                        dem::World* world_out = nullptr);

/// Version of the runner's part of checkpoint.bin (the world's part has dem::World::kStateVersion).
inline constexpr std::uint32_t kRunCheckpointVersion = 1;

/// The summary as JSON text.
std::string summary_json(const RunSummary& s);

/// Reads a LAMMPS `atom_style granular` data file: returns (diameter m, x m) per atom in file order.
struct DataAtom {
  double diameter = 0.0;  ///< m
  double density = 0.0;   ///< kg/m^3
  Vec3 x = Vec3::Zero();  ///< m
};
std::vector<DataAtom> read_lammps_granular_data(const std::filesystem::path& file);

}  // namespace plantdem::scenario
