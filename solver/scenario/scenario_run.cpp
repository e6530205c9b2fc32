// Scenario -> World, the run loop with its sensors, the CSV and JSON outputs, and the LAMMPS data reader.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "solver/error.hpp"
#include "solver/atomic_file.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/run_output.hpp"
#include "solver/io/stl_reader.hpp"
#include "solver/scenario/scenario.hpp"

namespace plantdem::scenario {

namespace {

using dem::World;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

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

World build_world(const ScenarioSpec& spec) {
  const std::string file = spec.source.string();
  const SimulationSpec& sim = spec.simulation;
  check(sim.duration > 0.0, file + ": simulation.duration", "is " + num(sim.duration) + " s; allowed range (0, inf)");
  check(sim.save_interval > 0.0, file + ": simulation.save_interval",
        "is " + num(sim.save_interval) + " s; allowed range (0, inf)");
  check(sim.world.skin >= 0.0, file + ": simulation.skin", "is " + num(sim.world.skin) + " m; allowed range [0, inf)");
  check(sim.world.global_damping >= 0.0, file + ": simulation.global_damping",
        "is " + num(sim.world.global_damping) + " 1/s; allowed range [0, inf)");
  check(sim.world.max_overlap_fraction > 0.0 && sim.world.max_overlap_fraction <= 1.0,
        file + ": simulation.max_overlap_fraction", "is " + num(sim.world.max_overlap_fraction) + "; allowed range (0, 1]");
  check(sim.world.time_step >= 0.0, file + ": simulation.time_step", "is " + num(sim.world.time_step) + " s; allowed range (0, inf)");
  check(sim.threads >= 0, file + ": simulation.threads", "is negative; allowed range [0, inf) (0: default)");
  World w(sim.world);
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
  // Clump templates: model files first, then inline ones (a later name replaces an earlier one).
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
  auto find_template = [&](const std::string& name, const std::string& where) -> const ClumpTemplate& {
    for (auto it = templates.rbegin(); it != templates.rend(); ++it)
      if (it->name == name) return *it;
    throw InputError(where + ".template", "unknown clump template '" + name + "'",
                     "define it under [[clump_templates]] or list its model file in model_files");
  };

  for (const SphereSpec& s : spec.spheres) {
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
  for (const BlockFillSpec& b : spec.blocks) {
    const int m = material_id(w, b.material, b.where + ".material");
    check(b.radius > 0.0, b.where + ".radius", "is " + num(b.radius) + " m; allowed range (0, inf)");
    check(b.spacing >= 2.0 * b.radius, b.where + ".spacing", "is " + num(b.spacing) + " m; allowed range [2 radius, inf)");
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
  for (const RandomFillSpec& rf : spec.random_fills) {
    const int m = material_id(w, rf.material, rf.where + ".material");
    check(rf.radius_min > 0.0 && rf.radius_max >= rf.radius_min, rf.where + ".radius_min",
          "radii must satisfy 0 < radius_min <= radius_max");
    check(rf.count >= 0, rf.where + ".count", "is negative");
    Rng rng{rf.seed};
    std::vector<Vec3> placed;
    std::vector<double> radii;
    const long max_tries = 1000L * std::max(rf.count, 1);
    // Rejection sampling against a cell hash of the spheres already placed.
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
      grid[static_cast<size_t>((c.z() * dims.y() + c.y()) * dims.x() + c.x())].push_back(static_cast<int>(placed.size()));
      placed.push_back(x);
      radii.push_back(r);
    }
    check(static_cast<int>(placed.size()) == rf.count, rf.where + ".count",
          "only " + std::to_string(placed.size()) + " of " + std::to_string(rf.count) + " spheres fit without overlap",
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
  for (const ParticleFileSpec& pf : spec.particle_files) {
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
      std::stable_sort(atoms.begin(), atoms.end(), [&](const DataAtom& a, const DataAtom& b) { return key(a) < key(b); });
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
  for (const ClumpSpec& c : spec.clumps) {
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
  for (const BondSpec& b : spec.bonds) w.add_bond(b.i, b.j);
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

class CheckpointIn {
 public:
  CheckpointIn(std::istream& in, std::string where) : in_(in), where_(std::move(where)) {}
  void raw(void* p, size_t n) {
    in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (static_cast<size_t>(in_.gcount()) != n)
      throw InputError(where_, "is truncated (it ends inside the runner's state)",
                       "the run that wrote it was interrupted or the file was cut; rerun without --resume");
  }
  template <class T>
  T get() {
    T v{};
    raw(&v, sizeof v);
    return v;
  }
  std::string str() {
    const auto n = get<std::uint64_t>();
    if (n > (1u << 20)) throw InputError(where_, "is corrupt (a name of " + std::to_string(n) + " bytes)", "rerun without --resume");
    std::string s(static_cast<size_t>(n), '\0');
    raw(s.data(), s.size());
    return s;
  }

 private:
  std::istream& in_;
  std::string where_;
};

template <class T>
void put_raw(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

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

RunSummary run_scenario(const ScenarioSpec& spec, const std::filesystem::path& run_dir, const RunOptions& options,
                        World* world_out) {
  if (spec.simulation.threads > 0) omp_set_num_threads(spec.simulation.threads);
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
  World w = build_world(spec);

  // Channels: name and how to read it from the world.
  struct Channel {
    std::string name;
    std::function<double(const World&)> read;
  };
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

  RunSummary s;
  s.sensors.resize(ch.size());
  std::vector<std::string> names;
  for (size_t c = 0; c < ch.size(); ++c) {
    s.sensors[c].name = ch[c].name;
    s.sensors[c].max = -1e300;
    s.sensors[c].min = 1e300;
    names.push_back(ch[c].name);
  }
  const double save_dt = spec.simulation.save_interval, snap_dt = spec.simulation.snapshot_interval;
  const double ckpt_dt = options.checkpoint_interval;
  RunnerState st;
  st.next_save = save_dt;
  st.next_snapshot = snap_dt;
  st.next_checkpoint = ckpt_dt;
  if (options.resume) {
    std::ifstream in(ckpt_file, std::ios::binary);
    CheckpointIn ci(in, ckpt_file.string());
    char magic[sizeof kCheckpointMagic];
    ci.raw(magic, sizeof magic);
    check(std::memcmp(magic, kCheckpointMagic, sizeof magic) == 0, ckpt_file.string(),
          "is not a plantdem run checkpoint (wrong magic bytes)", "give the checkpoint.bin written by plantdem run");
    const auto version = ci.get<std::uint32_t>();
    check(version == kRunCheckpointVersion, ckpt_file.string(),
          "has checkpoint version " + std::to_string(version) + "; this plantdem reads version " +
              std::to_string(kRunCheckpointVersion),
          "resume with the plantdem that wrote it, or rerun without --resume");
    const auto nch = ci.get<std::uint64_t>();
    std::vector<std::string> saved;
    for (std::uint64_t c = 0; c < nch && c <= names.size(); ++c) saved.push_back(ci.str());
    check(saved == names, ckpt_file.string(), "was written for other sensor channels (another scenario)",
          "resume with the scenario that wrote it, or rerun without --resume");
    for (auto& c : s.sensors) {
      c.last = ci.get<double>();
      c.max = ci.get<double>();
      c.min = ci.get<double>();
    }
    st.next_save = ci.get<double>();
    st.next_snapshot = ci.get<double>();
    st.next_checkpoint = ci.get<double>();
    st.csv_rows = ci.get<long>();
    st.h5_rows = ci.get<long>();
    st.snapshots = ci.get<long>();
    try {
      w.load_state(in);
    } catch (const InputError& e) {
      throw InputError(ckpt_file.string() + " (" + e.where() + ")", e.problem(), e.fix());
    }
    // The checkpoint interval may change on resume: the next one is due at most one interval away.
    if (ckpt_dt > 0.0) st.next_checkpoint = std::min(st.next_checkpoint, w.time() + ckpt_dt);
    s.resumed = true;
  }

  std::ofstream csv;
  std::optional<io::RunOutput> h5;
  if (!run_dir.empty()) {
    std::filesystem::create_directories(run_dir);
    const std::filesystem::path csv_file = run_dir / "sensors.csv";
    if (options.resume) {
      h5.emplace(io::RunOutput::resume(run_dir, names, st.h5_rows, st.snapshots));
      trim_csv(csv_file, st.csv_rows);
      csv.open(csv_file, std::ios::app);
    } else {
      csv.open(csv_file);
      if (csv) {
        csv << "# scenario = " << spec.source.string() << "\n# time_step_s = " << w.dt()
            << "\n# rayleigh_step_s = " << w.rayleigh_step() << "\ntime_s,step";
        for (const auto& c : ch) csv << "," << c.name;
        csv << "\n";
      }
      h5.emplace(io::RunOutput::create(run_dir, names, spec.source.string(), w.dt()));
    }
    if (!csv) throw InputError(csv_file.string(), "cannot be written", "check the -o folder");
    csv.precision(10);
  }
  std::vector<double> values(ch.size());
  auto sample = [&]() {
    for (size_t c = 0; c < ch.size(); ++c) {
      const double v = ch[c].read(w);
      values[c] = v;
      s.sensors[c].last = v;
      if (std::isfinite(v)) {
        s.sensors[c].max = std::max(s.sensors[c].max, v);
        s.sensors[c].min = std::min(s.sensors[c].min, v);
      }
    }
  };
  auto write_row = [&]() {
    if (!csv.is_open()) return;
    csv << w.time() << "," << w.step_count();
    for (double v : values) csv << "," << v;
    csv << "\n";
    ++st.csv_rows;
    h5->append_row(w.time(), w.step_count(), values);
  };
  auto snapshot = [&]() {
    if (h5) h5->snapshot(w);
  };
  // The outputs are flushed first, so they always hold at least what the checkpoint says they do.
  long last_checkpoint_step = -1;
  auto checkpoint = [&]() {
    csv.flush();
    h5->flush();
    st.h5_rows = h5->rows();
    st.snapshots = h5->snapshots();
    write_atomically(ckpt_file, [&](const std::filesystem::path& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      out.write(kCheckpointMagic, sizeof kCheckpointMagic);
      put_raw(out, kRunCheckpointVersion);
      put_raw(out, static_cast<std::uint64_t>(names.size()));
      for (const auto& n : names) {
        put_raw(out, static_cast<std::uint64_t>(n.size()));
        out.write(n.data(), static_cast<std::streamsize>(n.size()));
      }
      for (const auto& c : s.sensors) {
        put_raw(out, c.last);
        put_raw(out, c.max);
        put_raw(out, c.min);
      }
      put_raw(out, st.next_save);
      put_raw(out, st.next_snapshot);
      put_raw(out, st.next_checkpoint);
      put_raw(out, st.csv_rows);
      put_raw(out, st.h5_rows);
      put_raw(out, st.snapshots);
      w.save_state(out);
      out.close();
      if (!out) throw StageError("checkpoint", tmp.string() + ": writing failed (disk full?)");
    });
    ++s.checkpoints;
    last_checkpoint_step = w.step_count();
  };
  const double dt = w.dt();
  const double eps = 1e-9 * dt;
  if (!options.resume) {
    sample();
    write_row();
    if (snap_dt > 0.0) snapshot();
  }
  if (snap_dt <= 0.0) st.next_snapshot = 1e300;
  if (ckpt_dt <= 0.0) st.next_checkpoint = 1e300;
  const auto t0 = std::chrono::steady_clock::now();
  while (w.time() < spec.simulation.duration - eps) {
    w.step();
    sample();
    if (w.time() >= st.next_save - eps) {
      write_row();
      while (st.next_save <= w.time() + eps) st.next_save += save_dt;
    }
    if (w.time() >= st.next_snapshot - eps) {
      snapshot();
      while (st.next_snapshot <= w.time() + eps) st.next_snapshot += snap_dt;
    }
    if (w.time() >= st.next_checkpoint - eps) {
      while (st.next_checkpoint <= w.time() + eps) st.next_checkpoint += ckpt_dt;
      if (h5) checkpoint();
    }
  }
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (h5 && ckpt_dt > 0.0 && last_checkpoint_step != w.step_count()) checkpoint();  // the final state, to extend the run
  if (h5) {
    s.snapshots = h5->snapshots();
    csv.close();
    h5->finish();
  }
  for (auto& c : s.sensors)
    if (c.max < c.min) c.max = c.min = c.last;
  s.final_time = w.time();
  s.steps = w.step_count();
  s.particles = w.particles().size();
  s.bodies = w.bodies().size();
  s.time_step = w.dt();
  s.rayleigh_step = w.rayleigh_step();
  s.energies = w.energies();
  s.bonds = w.bond_counts();
  s.state_hash = w.state_hash();
  if (world_out) *world_out = std::move(w);
  return s;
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
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(s.state_hash));
  j["state_hash"] = hash;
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
