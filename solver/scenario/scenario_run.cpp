// Scenario -> World, the run loop with its sensors, the CSV and JSON outputs, and the LAMMPS data reader.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/run_output.hpp"
#include "solver/io/stl_reader.hpp"
#include "solver/scenario/scenario.hpp"
#include "support/binary_io.hpp"
#include "support/format.hpp"
#include "support/toml_strict.hpp"

namespace plantdem::scenario {

namespace {

using dem::World;

using support::num;

int material_id(const World& w, const std::string& name, const std::string& where) {
  const int id = w.interactions().material_id(name);
  if (id < 0) {
    std::string known;
    for (int k = 0; k < w.interactions().material_count(); ++k)
      known += (known.empty() ? "" : ", ") + w.interactions().material(k).name;
    throw InputError(where, "unknown material '" + name + "'", "define it under [[materials]] (known: " + known + ")");
  }
  return id;
}

// Uniform in [0, 1) from a 64-bit generator, the same on every platform.
struct Rng {
  unsigned long long s;
  double next() {
    s += 0x9E3779B97F4A7C15ull;  // splitmix64
    unsigned long long z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

// Mass properties of an inline template from its spheres (overlaps counted twice), re-centred on the
// centre of mass.
void complete_template(ClumpTemplate& t, double density) {
  double m = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& s : t.spheres) {
    const double ms = 4.0 / 3.0 * M_PI * std::pow(s.radius, 3) * density;
    m += ms;
    c += ms * s.center;
  }
  c /= m;
  for (auto& s : t.spheres) s.center -= c;
  dem::Mat3 inertia = dem::Mat3::Zero();
  for (const auto& s : t.spheres) {
    const double ms = 4.0 / 3.0 * M_PI * std::pow(s.radius, 3) * density;
    inertia += ms * (0.4 * s.radius * s.radius * dem::Mat3::Identity() +
                     s.center.squaredNorm() * dem::Mat3::Identity() - s.center * s.center.transpose());
  }
  if (t.mass <= 0.0) t.mass = m;
  if (t.inertia.isZero()) t.inertia = inertia * (t.mass / m);
  t.sphere_volume_sum = m / density;
}

void check(bool ok, const std::string& where, const std::string& problem, const std::string& fix = "") {
  if (!ok) throw InputError(where, problem, fix);
}

/// The triangles of a mesh geometry in its own frame (metres, rotated, relative to its reference point).
/// Errors name the STL file and line (or the inline key) of the offending triangle.
dem::TriangleMesh build_mesh(const MeshSpec& m, const std::string& where) {
  const dem::Mat3 rot = m.orientation.toRotationMatrix();
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::function<std::string(int)> where_triangle;
  std::string where_mesh;
  io::StlFacets stl;
  if (!m.file.empty()) {
    stl = io::read_stl(m.file);
    for (size_t k = 0; k < stl.corners.size(); ++k) {
      for (const Vec3& c : stl.corners[k]) vertices.push_back(c);
      const int b = static_cast<int>(3 * k);
      triangles.push_back({b, b + 1, b + 2});
    }
    where_mesh = m.file.string() + " (" + where + ".file)";
    where_triangle = [&](int t) { return io::stl_facet_where(m.file, stl, t); };
  } else {
    vertices = m.vertices;
    triangles = m.triangles;
    where_mesh = where + ".triangles";
    where_triangle = [&](int t) { return where + ".triangles[" + std::to_string(t) + "]"; };
  }
  for (Vec3& v : vertices) v = rot * (m.scale * v);
  return dem::TriangleMesh::build(std::move(vertices), std::move(triangles), where_mesh, where_triangle);
}

}  // namespace

std::vector<DataAtom> read_lammps_granular_data(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot be opened", "check particle_file.path");
  std::string line;
  long natoms = -1;
  bool atoms = false;
  std::vector<DataAtom> out;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    std::string body = hash == std::string::npos ? line : line.substr(0, hash);
    if (body.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!atoms) {
      std::istringstream ss(body);
      long n;
      std::string word;
      if (body.find("atoms") != std::string::npos && (ss >> n >> word) && word == "atoms") natoms = n;
      if (body.find("Atoms") != std::string::npos) atoms = true;
      if (lineno == 1) continue;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(body[body.find_first_not_of(" \t")]))) break;  // next section
    std::istringstream ss(body);
    long id, type;
    DataAtom a;
    if (!(ss >> id >> type >> a.diameter >> a.density >> a.x.x() >> a.x.y() >> a.x.z()))
      throw InputError(file.string() + ":" + std::to_string(lineno), "not an atom_style granular line",
                       "expected: id type diameter density x y z");
    out.push_back(a);
  }
  if (natoms >= 0 && static_cast<long>(out.size()) != natoms)
    throw InputError(file.string(), "header says " + std::to_string(natoms) + " atoms, found " +
                     std::to_string(out.size()), "the file is truncated or not atom_style granular");
  return out;
}

namespace {

/// The [simulation] values the World does not check itself.
void check_simulation(const std::string& file, const SimulationSpec& sim) {
  using support::Range;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const Range positive{0.0, inf, true, true}, non_negative{0.0, inf, false, true};
  check(positive.contains(sim.duration), file + ": simulation.duration", positive.problem(sim.duration, "s"));
  check(positive.contains(sim.save_interval), file + ": simulation.save_interval",
        positive.problem(sim.save_interval, "s"));
  check(non_negative.contains(sim.world.skin), file + ": simulation.skin",
        non_negative.problem(sim.world.skin, "m"));
  check(non_negative.contains(sim.world.global_damping), file + ": simulation.global_damping",
        non_negative.problem(sim.world.global_damping, "1/s"));
  const Range fraction{0.0, 1.0, true, false};
  check(fraction.contains(sim.world.max_overlap_fraction), file + ": simulation.max_overlap_fraction",
        fraction.problem(sim.world.max_overlap_fraction));
  // Zero picks the step; the message quotes the range of a step the user gives.
  check(sim.world.time_step >= 0.0, file + ": simulation.time_step",
        positive.problem(sim.world.time_step, "s"));
  check(sim.threads >= 0, file + ": simulation.threads", "is negative; allowed range [0, inf) (0: default)");
}

/// Materials, the default interaction and the pair interactions.
void add_materials(World& w, const ScenarioSpec& spec) {
  const std::string file = spec.source.string();
  for (size_t k = 0; k < spec.materials.size(); ++k) {
    const std::string where = file + ": materials[" + std::to_string(k) + "]";
    dem::validate_material(spec.materials[k], where);
    check(w.interactions().material_id(spec.materials[k].name) < 0, where + ".name",
          "material '" + spec.materials[k].name + "' is defined twice");
    w.add_material(spec.materials[k]);
  }
  if (spec.default_interaction) {
    dem::validate_interaction(*spec.default_interaction, file + ": default_interaction");
    w.interactions().set_default(*spec.default_interaction);
  }
  for (const InteractionSpec& is : spec.interactions) {
    dem::validate_interaction(is.params, is.where);
    const int a = material_id(w, is.material_a, is.where + ".materials");
    const int b = material_id(w, is.material_b, is.where + ".materials");
    w.interactions().set(a, b, is.params);
  }
}

/// Clump templates: model files first (their materials join the world), then inline ones; a later
/// name replaces an earlier one.
std::vector<ClumpTemplate> collect_templates(World& w, const ScenarioSpec& spec) {
  const std::string file = spec.source.string();
  std::vector<ClumpTemplate> templates;
  for (const auto& mf : spec.model_files) {
    const Model model = io::read_model(mf);
    for (const auto& m : model.materials)
      if (w.interactions().material_id(m.name) < 0) {
        dem::validate_material(m, mf.string() + ": materials." + m.name);
        w.add_material(m);
      }
    for (const auto& t : model.templates) templates.push_back(t);
  }
  for (size_t k = 0; k < spec.templates.size(); ++k) {
    ClumpTemplate t = spec.templates[k];
    const std::string where = file + ": clump_templates[" + std::to_string(k) + "]";
    for (const auto& s : t.spheres) check(s.radius > 0.0, where + ".spheres.radius", "is not positive; allowed range (0, inf) m");
    if (t.mass <= 0.0 || t.inertia.isZero()) {
      check(!t.material.empty(), where + ".material", "missing: needed to compute the mass from the spheres",
            "give material, or mass and inertia");
      complete_template(t, w.interactions().material(material_id(w, t.material, where + ".material")).density);
    }
    templates.push_back(t);
  }
  return templates;
}

void add_spheres(World& w, const std::vector<SphereSpec>& spheres) {
  for (const SphereSpec& s : spheres) {
    dem::SphereDef d;
    d.material = material_id(w, s.material, s.where + ".material");
    check(s.radius > 0.0, s.where + ".radius", "is " + num(s.radius) + " m; allowed range (0, inf)");
    d.radius = s.radius;
    d.position = s.position;
    d.velocity = s.velocity;
    d.angular_velocity = s.angular_velocity;
    d.contact_radius = s.contact_radius;
    d.motion = s.prescribed ? dem::Motion::prescribed : dem::Motion::free;
    d.external_force = s.external_force;
    try {
      w.add_sphere(d);
    } catch (const InputError& e) {
      throw InputError(s.where, e.problem(), e.fix());
    }
  }
}

void add_block_fill(World& w, const BlockFillSpec& b) {
  const int m = material_id(w, b.material, b.where + ".material");
  check(b.radius > 0.0, b.where + ".radius", "is " + num(b.radius) + " m; allowed range (0, inf)");
  check(b.spacing >= 2.0 * b.radius, b.where + ".spacing",
        "is " + num(b.spacing) + " m; allowed range [2 radius, inf)");
  const Vec3 lo = b.min + Vec3::Constant(b.radius), hi = b.max - Vec3::Constant(b.radius);
  check((hi - lo).minCoeff() >= 0.0, b.where, "box is smaller than one sphere");
  const Eigen::Vector3i cnt = ((hi - lo) / b.spacing).array().floor().cast<int>() + 1;
  for (int iz = 0; iz < cnt.z(); ++iz)
    for (int iy = 0; iy < cnt.y(); ++iy)
      for (int ix = 0; ix < cnt.x(); ++ix) {
        dem::SphereDef d;
        d.material = m;
        d.radius = b.radius;
        d.position = lo + b.spacing * Vec3(ix, iy, iz);
        d.velocity = b.velocity;
        if (b.contact_radius_scale) d.contact_radius = b.radius * *b.contact_radius_scale;
        w.add_sphere(d);
      }
}

/// Random sequential addition of equal spheres saturates at a solid fraction of 0.383 (Torquato, Uche
/// and Stillinger, Phys. Rev. E 74, 061308, 2006), and approaches it slowly (the gap falls as the cube
/// root of the tries): with the fill's budget of 1000 tries a sphere, the fills we tried reached 0.33 in
/// a box 12 diameters wide and 0.34 to 0.35 in one 37 wide, whatever the count. A fill whose spheres,
/// even all at radius_min, would take more than kRandomFillReach of the box is refused at once; one just
/// below it (0.345 to 0.36) may still spend its budget before it is refused.
constexpr double kRandomFillReach = 0.36;
/// Cells of the placement hash (one list each) beyond which the box is far too large for its spheres.
constexpr double kRandomFillMaxCells = 5e7;

/// The requests a random fill cannot meet, refused before any placement is tried: radii and box that
/// are not finite or leave no room, a cell hash too large to hold, or spheres whose volume alone
/// exceeds what random placement reaches in the box.
void check_random_fill(const RandomFillSpec& rf) {
  check(std::isfinite(rf.radius_min) && std::isfinite(rf.radius_max) && rf.radius_min > 0.0 &&
            rf.radius_max >= rf.radius_min,
        rf.where + ".radius_min",
        "is " + num(rf.radius_min) + " m with radius_max " + num(rf.radius_max) +
            " m; the radii must be finite with 0 < radius_min <= radius_max");
  check(rf.count >= 0, rf.where + ".count", "is negative");
  check(rf.min.allFinite() && rf.max.allFinite(), rf.where + ".min", "the box holds a number that is not finite");
  const Vec3 ext = rf.max - rf.min;
  check((ext.array() >= 2.0 * rf.radius_max).all(), rf.where + ".max",
        "the box (" + num(ext.x()) + " x " + num(ext.y()) + " x " + num(ext.z()) +
            " m) is narrower than a sphere of radius_max = " + num(rf.radius_max) + " m",
        "make max - min at least 2 radius_max along each axis");
  const Vec3 cells = ext / (2.0 * rf.radius_max) + Vec3::Ones();
  check(cells.prod() <= kRandomFillMaxCells, rf.where + ".max",
        "the box is " + num(cells.prod()) + " cells of 2 radius_max, too large for its spheres",
        "shrink the box or use larger spheres");
  // The least volume the spheres can take: every one at radius_min.
  const double fraction = rf.count * 4.0 / 3.0 * M_PI * std::pow(rf.radius_min, 3) / ext.prod();
  if (fraction > kRandomFillReach)
    throw InputError(rf.where + ".count",
                     std::to_string(rf.count) + " spheres of radius_min " + num(rf.radius_min) +
                         " m alone would fill " + num(100.0 * fraction) +
                         " % of the box; random non-overlapping placement reaches at most about " +
                         num(100.0 * kRandomFillReach) + " % (38.3 % after endless tries)",
                     "enlarge the box, lower the count below " +
                         std::to_string(static_cast<long>(std::floor(rf.count * kRandomFillReach / fraction))) +
                         ", or use a block_fill (a lattice, up to 52 %)");
}

/// Random non-overlapping spheres by rejection sampling against a cell hash of those already placed.
void add_random_fill(World& w, const RandomFillSpec& rf) {
  const int m = material_id(w, rf.material, rf.where + ".material");
  check_random_fill(rf);
  Rng rng{rf.seed};
  std::vector<Vec3> placed;
  std::vector<double> radii;
  const long max_tries = 1000L * std::max(rf.count, 1);
  const double cell = 2.0 * rf.radius_max;
  const Vec3 ext = rf.max - rf.min;
  const Eigen::Vector3i dims = (ext / cell).array().floor().cast<int>() + 1;
  std::vector<std::vector<int>> grid(static_cast<size_t>(dims.prod()));
  auto cell_of = [&](const Vec3& x) {
    Eigen::Vector3i c = ((x - rf.min) / cell).array().floor().cast<int>();
    c = c.cwiseMax(0).cwiseMin(dims - Eigen::Vector3i::Ones());
    return c;
  };
  long tries = 0;
  while (static_cast<int>(placed.size()) < rf.count && tries < max_tries) {
    ++tries;
    const double r = rf.radius_min + (rf.radius_max - rf.radius_min) * rng.next();
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = rf.min[k] + r + (ext[k] - 2.0 * r) * rng.next();
    const Eigen::Vector3i c = cell_of(x);
    bool ok = true;
    for (int dz = -1; dz <= 1 && ok; ++dz)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const Eigen::Vector3i q = c + Eigen::Vector3i(dx, dy, dz);
          if ((q.array() < 0).any() || (q.array() >= dims.array()).any()) continue;
          for (int o : grid[static_cast<size_t>((q.z() * dims.y() + q.y()) * dims.x() + q.x())])
            if ((placed[o] - x).norm() < radii[o] + r) {
              ok = false;
              break;
            }
        }
    if (!ok) continue;
    grid[static_cast<size_t>((c.z() * dims.y() + c.y()) * dims.x() + c.x())].push_back(
        static_cast<int>(placed.size()));
    placed.push_back(x);
    radii.push_back(r);
  }
  check(static_cast<int>(placed.size()) == rf.count, rf.where + ".count",
        "only " + std::to_string(placed.size()) + " of " + std::to_string(rf.count) +
            " spheres fit without overlap",
        "enlarge the box or lower the count");
  for (size_t k = 0; k < placed.size(); ++k) {
    dem::SphereDef d;
    d.material = m;
    d.radius = radii[k];
    d.position = placed[k];
    if (rf.contact_radius_scale) d.contact_radius = radii[k] * *rf.contact_radius_scale;
    w.add_sphere(d);
  }
}

void add_particle_file(World& w, const ParticleFileSpec& pf) {
  const int m = material_id(w, pf.material, pf.where + ".material");
  std::vector<DataAtom> atoms = read_lammps_granular_data(pf.path);
  if (pf.sort_spatially && !atoms.empty()) {
    double dmax = 0.0;
    Vec3 lo = atoms[0].x;
    for (const auto& a : atoms) {
      dmax = std::max(dmax, a.diameter);
      lo = lo.cwiseMin(a.x);
    }
    auto key = [&](const DataAtom& a) {
      const Eigen::Vector3i c = ((a.x - lo) / dmax).array().floor().cast<int>();
      return std::tuple<int, int, int>(c.z(), c.y(), c.x());
    };
    std::stable_sort(atoms.begin(), atoms.end(),
                     [&](const DataAtom& a, const DataAtom& b) { return key(a) < key(b); });
  }
  for (const auto& a : atoms) {
    dem::SphereDef d;
    d.material = m;
    d.radius = 0.5 * a.diameter;
    d.position = a.x;
    if (pf.contact_radius_scale) d.contact_radius = d.radius * *pf.contact_radius_scale;
    w.add_sphere(d);
  }
}

void add_clumps(World& w, const std::vector<ClumpSpec>& clumps, const std::vector<ClumpTemplate>& templates) {
  auto find_template = [&](const std::string& name, const std::string& where) -> const ClumpTemplate& {
    for (auto it = templates.rbegin(); it != templates.rend(); ++it)
      if (it->name == name) return *it;
    throw InputError(where + ".template", "unknown clump template '" + name + "'",
                     "define it under [[clump_templates]] or list its model file in model_files");
  };
  for (const ClumpSpec& c : clumps) {
    const ClumpTemplate& t = find_template(c.template_name, c.where);
    dem::ClumpDef d;
    d.shape = t;
    const std::string mat = c.material.empty() ? t.material : c.material;
    check(!mat.empty(), c.where + ".material", "missing and the template names none");
    d.material = material_id(w, mat, c.where + ".material");
    d.position = c.position;
    d.orientation = c.orientation;
    d.velocity = c.velocity;
    d.angular_velocity = c.angular_velocity;
    d.contact_radius_scale = c.contact_radius_scale;
    w.add_clump(d);
  }
}

/// Geometries (names unique), then the velocity monitors that name them.
void add_geometries(World& w, const ScenarioSpec& spec) {
  for (const GeometrySpec& g : spec.geometries) {
    dem::GeometryDef d = g.def;
    d.material = material_id(w, g.material, g.where + ".material");
    if (g.mesh) d.mesh = std::make_shared<const dem::TriangleMesh>(build_mesh(*g.mesh, g.where));
    for (const auto& other : w.geometries())
      check(other.def.name != d.name, g.where + ".name", "geometry name '" + d.name + "' is used twice");
    w.add_geometry(d);
  }
  for (const auto& vm : spec.velocity_monitors) {
    bool found = false;
    for (const auto& g : w.geometries()) found = found || g.def.name == vm.geometry;
    check(found, vm.where + ".geometry", "unknown geometry '" + vm.geometry + "'");
    material_id(w, vm.group_material, vm.where + ".group_material");
  }
}

}  // namespace

World build_world(const ScenarioSpec& spec) {
  const std::string file = spec.source.string();
  const SimulationSpec& sim = spec.simulation;
  check_simulation(file, sim);
  World w(sim.world);
  w.set_threads(sim.threads);
  add_materials(w, spec);
  const std::vector<ClumpTemplate> templates = collect_templates(w, spec);
  add_spheres(w, spec.spheres);
  for (const BlockFillSpec& b : spec.blocks) add_block_fill(w, b);
  for (const RandomFillSpec& rf : spec.random_fills) add_random_fill(w, rf);
  for (const ParticleFileSpec& pf : spec.particle_files) add_particle_file(w, pf);
  add_clumps(w, spec.clumps, templates);
  for (const BondSpec& b : spec.bonds) w.add_bond(b.i, b.j);
  add_geometries(w, spec);
  try {
    w.initialize();
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.where(), e.problem(), e.fix());
  }
  return w;
}

namespace {

// checkpoint.bin: the runner's part (version kRunCheckpointVersion), then the world's part
// (World::save_state, its own version). The runner's part holds where the outputs stood at the
// checkpoint, so a resumed run trims them back there and continues them.
constexpr char kCheckpointMagic[16] = {'p', 'l', 'a', 'n', 't', 'd', 'e', 'm', '-', 'r', 'u', 'n', 0, 0, 0, 0};

struct RunnerState {
  double next_save = 0.0, next_snapshot = 0.0, next_checkpoint = 0.0;  // s
  long csv_rows = 0, h5_rows = 0, snapshots = 0;
};

/// The runner's part of checkpoint.bin, read back; a short file names the runner's state.
class CheckpointIn {
  static std::string truncated() { return "is truncated (it ends inside the runner's state)"; }

 public:
  CheckpointIn(std::istream& in, const std::string& where)
      : where_(where),
        in_(in, where, truncated,
            "the run that wrote it was interrupted or the file was cut; "
            "rerun without --resume") {}
  void raw(void* p, size_t n) { in_.bytes(p, n); }
  template <class T>
  T get() {
    return in_.pod<T>();
  }
  std::string str() {
    const auto n = get<std::uint64_t>();
    if (n > (1u << 20))
      throw InputError(where_, "is corrupt (a name of " + std::to_string(n) + " bytes)",
                       "rerun without --resume");
    std::string s(static_cast<size_t>(n), '\0');
    raw(s.data(), s.size());
    return s;
  }

 private:
  std::string where_;
  support::BinaryReader in_;
};

/// Keeps the header and the first `rows` data rows of an existing sensors.csv (rewritten atomically).
void trim_csv(const std::filesystem::path& file, long rows) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "is missing: the run's sensor rows cannot be continued", "rerun without --resume");
  std::string text, line;
  long data = 0;
  bool header_seen = false;
  while (data < rows && std::getline(in, line)) {
    text += line + "\n";
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    ++data;
  }
  if (data < rows)
    throw InputError(file.string(), "holds " + std::to_string(data) + " rows, the checkpoint " + std::to_string(rows),
                     "rerun without --resume");
  write_text_atomically(file, text);
}

}  // namespace

RunSummary run_scenario(const ScenarioSpec& spec, const std::filesystem::path& run_dir, World* world_out) {
  return run_scenario(spec, run_dir, RunOptions{}, world_out);
}

namespace {

/// One sensor channel: its CSV column name and how to read it from the world.
struct Channel {
  std::string name;
  std::function<double(const World&)> read;
};

/// The channels of a run: energies, bonds and contacts, each geometry's force and torque (and its
/// position when it moves), then the velocity monitors.
std::vector<Channel> make_channels(const World& w, const ScenarioSpec& spec) {
  std::vector<Channel> ch;
  ch.push_back({"kinetic_energy_J", [](const World& x) { return x.energies().kinetic(); }});
  ch.push_back({"elastic_energy_J", [](const World& x) { return x.energies().elastic(); }});
  ch.push_back({"bonds_intact", [](const World& x) { return static_cast<double>(x.bond_counts().intact); }});
  ch.push_back({"bonds_broken", [](const World& x) { return static_cast<double>(x.bond_counts().broken); }});
  ch.push_back({"contacts", [](const World& x) { return static_cast<double>(x.contact_count()); }});
  for (size_t g = 0; g < w.geometries().size(); ++g) {
    const std::string n = w.geometries()[g].def.name;
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      ch.push_back({n + "_F" + axes[k] + "_N", [g, k](const World& x) { return x.geometries()[g].force[k]; }});
    for (int k = 0; k < 3; ++k)
      ch.push_back({n + "_T" + axes[k] + "_Nm", [g, k](const World& x) { return x.geometries()[g].torque[k]; }});
    if (!w.geometries()[g].def.velocity_profile.empty() || w.geometries()[g].def.servo)
      for (int k = 0; k < 3; ++k)
        ch.push_back({n + "_" + axes[k] + "_m", [g, k](const World& x) { return x.geometries()[g].position[k]; }});
  }
  for (const auto& vm : spec.velocity_monitors) {
    size_t gi = 0;
    for (size_t g = 0; g < w.geometries().size(); ++g)
      if (w.geometries()[g].def.name == vm.geometry) gi = g;
    const int mat = w.interactions().material_id(vm.group_material);
    const Vec3 axis = vm.axis;
    ch.push_back({vm.name + "_eta", [gi, mat, axis](const World& x) {
                    const auto& p = x.particles();
                    double m = 0.0;
                    Vec3 mv = Vec3::Zero();
                    for (int i = 0; i < p.size(); ++i)
                      if (p.material[i] == mat) {
                        m += p.m[i];
                        mv += p.m[i] * p.v[i];
                      }
                    const double vg = m > 0.0 ? (mv / m).dot(axis) : 0.0;
                    const double vp = x.geometries()[gi].velocity.dot(axis);
                    return std::abs(vg) > 1e-12 ? vp / vg : 0.0;  // eta undefined while the group rests
                  }});
  }
  return ch;
}

/// A scenario's run: the world, its channels and outputs, and the runner's state a checkpoint keeps.
class ScenarioRun {
 public:
  ScenarioRun(const ScenarioSpec& spec, const std::filesystem::path& run_dir, const RunOptions& options)
      : spec_(spec),
        run_dir_(run_dir),
        options_(options),
        ckpt_file_(run_dir / "checkpoint.bin"),
        w_(build_world(spec)),
        ch_(make_channels(w_, spec)) {
    s_.sensors.resize(ch_.size());
    for (size_t c = 0; c < ch_.size(); ++c) {
      s_.sensors[c].name = ch_[c].name;
      s_.sensors[c].max = -1e300;
      s_.sensors[c].min = 1e300;
      names_.push_back(ch_[c].name);
    }
    values_.resize(ch_.size());
    st_.next_save = spec.simulation.save_interval;
    st_.next_snapshot = spec.simulation.snapshot_interval;
    st_.next_checkpoint = options.checkpoint_interval;
  }

  /// Restores the runner's state and the world from checkpoint.bin.
  void resume();
  /// sensors.csv and run.h5: created, or trimmed back to the checkpoint and continued.
  void open_outputs();
  /// Steps to the end of the simulation, sampling, writing and checkpointing on their intervals.
  void run();
  /// The summary; the world moves out through `world_out` if given.
  RunSummary finish(World* world_out);

 private:
  void sample();
  void write_row();
  void snapshot() {
    if (h5_) h5_->snapshot(w_);
  }
  void checkpoint();

  const ScenarioSpec& spec_;
  const std::filesystem::path run_dir_;
  const RunOptions& options_;
  const std::filesystem::path ckpt_file_;
  World w_;
  std::vector<Channel> ch_;
  std::vector<std::string> names_;
  std::vector<double> values_;
  RunSummary s_;
  RunnerState st_;
  std::ofstream csv_;
  std::optional<io::RunOutput> h5_;
  long last_checkpoint_step_ = -1;
};

void ScenarioRun::resume() {
  std::ifstream in(ckpt_file_, std::ios::binary);
  CheckpointIn ci(in, ckpt_file_.string());
  char magic[sizeof kCheckpointMagic];
  ci.raw(magic, sizeof magic);
  check(std::memcmp(magic, kCheckpointMagic, sizeof magic) == 0, ckpt_file_.string(),
        "is not a plantdem run checkpoint (wrong magic bytes)",
        "give the checkpoint.bin written by plantdem run");
  const auto version = ci.get<std::uint32_t>();
  check(version == kRunCheckpointVersion, ckpt_file_.string(),
        "has checkpoint version " + std::to_string(version) + "; this plantdem reads version " +
            std::to_string(kRunCheckpointVersion),
        "resume with the plantdem that wrote it, or rerun without --resume");
  const auto nch = ci.get<std::uint64_t>();
  std::vector<std::string> saved;
  for (std::uint64_t c = 0; c < nch && c <= names_.size(); ++c) saved.push_back(ci.str());
  check(saved == names_, ckpt_file_.string(), "was written for other sensor channels (another scenario)",
        "resume with the scenario that wrote it, or rerun without --resume");
  for (auto& c : s_.sensors) {
    c.last = ci.get<double>();
    c.max = ci.get<double>();
    c.min = ci.get<double>();
  }
  st_.next_save = ci.get<double>();
  st_.next_snapshot = ci.get<double>();
  st_.next_checkpoint = ci.get<double>();
  st_.csv_rows = ci.get<long>();
  st_.h5_rows = ci.get<long>();
  st_.snapshots = ci.get<long>();
  try {
    w_.load_state(in);
  } catch (const InputError& e) {
    throw InputError(ckpt_file_.string() + " (" + e.where() + ")", e.problem(), e.fix());
  }
  // The checkpoint interval may change on resume: the next one is due at most one interval away.
  const double ckpt_dt = options_.checkpoint_interval;
  if (ckpt_dt > 0.0) st_.next_checkpoint = std::min(st_.next_checkpoint, w_.time() + ckpt_dt);
  s_.resumed = true;
}

void ScenarioRun::open_outputs() {
  if (run_dir_.empty()) return;
  std::filesystem::create_directories(run_dir_);
  const std::filesystem::path csv_file = run_dir_ / "sensors.csv";
  if (options_.resume) {
    h5_.emplace(io::RunOutput::resume(run_dir_, names_, st_.h5_rows, st_.snapshots));
    trim_csv(csv_file, st_.csv_rows);
    csv_.open(csv_file, std::ios::app);
  } else {
    csv_.open(csv_file);
    if (csv_) {
      csv_ << "# scenario = " << spec_.source.string() << "\n# time_step_s = " << w_.dt()
           << "\n# rayleigh_step_s = " << w_.rayleigh_step() << "\ntime_s,step";
      for (const auto& c : ch_) csv_ << "," << c.name;
      csv_ << "\n";
    }
    h5_.emplace(io::RunOutput::create(run_dir_, names_, spec_.source.string(), w_.dt()));
  }
  if (!csv_) throw InputError(csv_file.string(), "cannot be written", "check the -o folder");
  csv_.precision(10);
}

void ScenarioRun::sample() {
  for (size_t c = 0; c < ch_.size(); ++c) {
    const double v = ch_[c].read(w_);
    values_[c] = v;
    s_.sensors[c].last = v;
    if (std::isfinite(v)) {
      s_.sensors[c].max = std::max(s_.sensors[c].max, v);
      s_.sensors[c].min = std::min(s_.sensors[c].min, v);
    }
  }
}

void ScenarioRun::write_row() {
  if (!csv_.is_open()) return;
  csv_ << w_.time() << "," << w_.step_count();
  for (double v : values_) csv_ << "," << v;
  csv_ << "\n";
  ++st_.csv_rows;
  h5_->append_row(w_.time(), w_.step_count(), values_);
}

// The outputs are flushed first, so they always hold at least what the checkpoint says they do.
void ScenarioRun::checkpoint() {
  csv_.flush();
  h5_->flush();
  st_.h5_rows = h5_->rows();
  st_.snapshots = h5_->snapshots();
  write_atomically(ckpt_file_, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    support::BinaryWriter bw(out);
    bw.bytes(kCheckpointMagic, sizeof kCheckpointMagic);
    bw.pod(kRunCheckpointVersion);
    bw.pod(static_cast<std::uint64_t>(names_.size()));
    for (const auto& n : names_) bw.str(n);
    for (const auto& c : s_.sensors) {
      bw.pod(c.last);
      bw.pod(c.max);
      bw.pod(c.min);
    }
    bw.pod(st_.next_save);
    bw.pod(st_.next_snapshot);
    bw.pod(st_.next_checkpoint);
    bw.pod(st_.csv_rows);
    bw.pod(st_.h5_rows);
    bw.pod(st_.snapshots);
    w_.save_state(out);
    out.close();
    if (!out) throw StageError("checkpoint", tmp.string() + ": writing failed (disk full?)");
  });
  ++s_.checkpoints;
  last_checkpoint_step_ = w_.step_count();
}

void ScenarioRun::run() {
  const double save_dt = spec_.simulation.save_interval, snap_dt = spec_.simulation.snapshot_interval;
  const double ckpt_dt = options_.checkpoint_interval;
  const double dt = w_.dt();
  const double eps = 1e-9 * dt;
  if (!options_.resume) {
    sample();
    write_row();
    if (snap_dt > 0.0) snapshot();
  }
  if (snap_dt <= 0.0) st_.next_snapshot = 1e300;
  if (ckpt_dt <= 0.0) st_.next_checkpoint = 1e300;
  const auto t0 = std::chrono::steady_clock::now();
  while (w_.time() < spec_.simulation.duration - eps) {
    w_.step();
    sample();
    if (w_.time() >= st_.next_save - eps) {
      write_row();
      while (st_.next_save <= w_.time() + eps) st_.next_save += save_dt;
    }
    if (w_.time() >= st_.next_snapshot - eps) {
      snapshot();
      while (st_.next_snapshot <= w_.time() + eps) st_.next_snapshot += snap_dt;
    }
    if (w_.time() >= st_.next_checkpoint - eps) {
      while (st_.next_checkpoint <= w_.time() + eps) st_.next_checkpoint += ckpt_dt;
      if (h5_) checkpoint();
    }
  }
  s_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The final state, to extend the run.
  if (h5_ && ckpt_dt > 0.0 && last_checkpoint_step_ != w_.step_count()) checkpoint();
}

RunSummary ScenarioRun::finish(World* world_out) {
  if (h5_) {
    s_.snapshots = h5_->snapshots();
    csv_.close();
    h5_->finish();
  }
  for (auto& c : s_.sensors)
    if (c.max < c.min) c.max = c.min = c.last;
  s_.final_time = w_.time();
  s_.steps = w_.step_count();
  s_.particles = w_.particles().size();
  s_.bodies = w_.bodies().size();
  s_.time_step = w_.dt();
  s_.rayleigh_step = w_.rayleigh_step();
  s_.energies = w_.energies();
  s_.bonds = w_.bond_counts();
  s_.state_hash = w_.state_hash();
  if (world_out) *world_out = std::move(w_);
  return s_;
}

}  // namespace

RunSummary run_scenario(const ScenarioSpec& spec, const std::filesystem::path& run_dir,
                        const RunOptions& options, World* world_out) {
  const std::string file = spec.source.string();
  check(spec.simulation.snapshot_interval >= 0.0, file + ": simulation.snapshot_interval",
        "is " + num(spec.simulation.snapshot_interval) + " s; allowed range [0, inf) (0: no snapshots)");
  check(options.checkpoint_interval >= 0.0, "--checkpoint-interval",
        "is " + num(options.checkpoint_interval) + " s; allowed range [0, inf) (0: no checkpoints)");
  check(run_dir.empty() ? !(options.resume || options.checkpoint_interval > 0.0) : true, "-o",
        "checkpoints need a run folder", "pass -o RUN_DIR");
  const std::filesystem::path ckpt_file = run_dir / "checkpoint.bin";
  if (options.resume)
    check(std::filesystem::exists(ckpt_file), ckpt_file.string(), "is missing: nothing to resume",
          "run with --checkpoint-interval first, or without --resume");
  ScenarioRun run(spec, run_dir, options);
  if (options.resume) run.resume();
  run.open_outputs();
  run.run();
  return run.finish(world_out);
}

std::string summary_json(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["final_time_s"] = s.final_time;
  j["steps"] = s.steps;
  j["particles"] = s.particles;
  j["clumps"] = s.bodies;
  j["time_step_s"] = s.time_step;
  j["rayleigh_step_s"] = s.rayleigh_step;
  j["wall_time_s"] = s.wall_seconds;
  j["snapshots"] = s.snapshots;
  j["checkpoints"] = s.checkpoints;
  j["resumed"] = s.resumed;
  j["state_hash"] = support::hex64(s.state_hash);
  j["energies"] = {{"kinetic_translational_J", s.energies.kinetic_translational},
                   {"kinetic_rotational_J", s.energies.kinetic_rotational},
                   {"elastic_contact_J", s.energies.elastic_contact},
                   {"elastic_bond_J", s.energies.elastic_bond},
                   {"gravitational_J", s.energies.gravitational}};
  j["bonds"] = {{"intact", s.bonds.intact}, {"broken", s.bonds.broken}};
  nlohmann::ordered_json sensors = nlohmann::ordered_json::object();
  for (const auto& c : s.sensors) sensors[c.name] = {{"last", c.last}, {"peak", c.peak()}, {"max", c.max}, {"min", c.min}};
  j["sensors"] = sensors;
  return j.dump(2) + "\n";
}

}  // namespace plantdem::scenario
