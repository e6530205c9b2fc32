// The scenario file format (TOML, docs/scenario-format.md) -> ScenarioSpec. The only code that knows
// the format. Unknown keys are errors: a misspelt key silently ignored is a wrong simulation.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "solver/error.hpp"
#include "solver/scenario/scenario.hpp"
#include "solver/timestep.hpp"
#include "support/format.hpp"
#include "support/toml_strict.hpp"

namespace plantdem::scenario {

namespace {

using dem::GeometryKind;
using Reader = support::TomlTable;

// The scenario's words for a missing or mistyped key; the place is "FILE: path.key".

double number(Reader& r, const std::string& key, std::optional<double> def = std::nullopt) {
  if (auto v = r.number(key)) return *v;
  if (!def) r.fail(key, "missing", "this key is required (a number)");
  return *def;
}

long integer(Reader& r, const std::string& key, std::optional<long> def = std::nullopt) {
  if (auto v = r.integer(key)) return static_cast<long>(*v);
  if (!def) r.fail(key, "missing", "this key is required (an integer)");
  return *def;
}

bool boolean(Reader& r, const std::string& key, bool def) { return r.boolean(key).value_or(def); }

std::string string(Reader& r, const std::string& key, std::optional<std::string> def = std::nullopt) {
  if (auto v = r.string(key)) return *v;
  if (!def) r.fail(key, "missing", "this key is required (a string)");
  return *def;
}

Vec3 vec3(Reader& r, const std::string& key, std::optional<Vec3> def = std::nullopt) {
  const toml::array* a = r.array(key, "is not an array of 3 numbers", 3);
  if (!a) {
    if (!def) r.fail(key, "missing", "this key is required (an array of 3 numbers)");
    return *def;
  }
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    auto x = (*a)[static_cast<size_t>(k)].value<double>();
    if (!x) r.fail(key, "element " + std::to_string(k) + " is not a number");
    v[k] = *x;
  }
  return v;
}

/// Array of tables (optional, empty when absent).
std::vector<Reader> tables(Reader& r, const std::string& key) {
  return r.tables(key, "is not an array of tables", "write [[" + key + "]] sections");
}

/// Rejects keys nobody read.
void finish(const Reader& r) {
  r.finish("unknown key", "check the spelling against docs/scenario-format.md");
}

dem::InteractionParams read_interaction(Reader& r) {
  dem::InteractionParams p;
  const std::string law = string(r, "law", std::string("hertz_mindlin"));
  const auto l = dem::contact_law_from_name(law);
  if (!l) {
    std::string names;
    for (const auto& e : dem::kContactLaws) names += (names.empty() ? "" : ", ") + std::string(e.name);
    r.fail("law", "unknown contact law '" + law + "'", "use one of: " + names);
  }
  p.law = *l;
  p.restitution = number(r, "restitution");
  p.static_friction = number(r, "static_friction");
  p.rolling_friction = number(r, "rolling_friction", 0.0);
  p.surface_energy = number(r, "surface_energy", 0.0);
  if (auto b = r.table("bond")) {
    dem::BondParams bp;
    bp.normal_stiffness = number(*b, "normal_stiffness");
    bp.shear_stiffness = number(*b, "shear_stiffness", bp.normal_stiffness);
    bp.critical_normal_stress = number(*b, "critical_normal_stress");
    bp.critical_shear_stress = number(*b, "critical_shear_stress", bp.critical_normal_stress);
    bp.radius = b->number("radius");
    finish(*b);
    p.bond = bp;
  }
  return p;
}

std::vector<dem::VelocityKey> read_profile(Reader& r) {
  std::vector<dem::VelocityKey> keys;
  for (Reader& k : tables(r, "velocity_profile")) {
    dem::VelocityKey key;
    key.t_start = number(k, "t_start");
    key.velocity = vec3(k, "velocity");
    finish(k);
    keys.push_back(key);
  }
  if (r.has("velocity")) {
    if (!keys.empty()) r.fail("velocity", "given together with velocity_profile", "use one of the two");
    keys.push_back({0.0, vec3(r, "velocity")});
  }
  for (size_t k = 1; k < keys.size(); ++k)
    if (keys[k].t_start < keys[k - 1].t_start)
      r.fail("velocity_profile", "t_start values are not ascending", "sort the profile by time");
  return keys;
}

dem::Quat read_orientation(Reader& r) {
  if (!r.has("orientation")) return dem::Quat::Identity();
  const toml::array* a = r.get("orientation")->as_array();
  if (!a || a->size() != 4) r.fail("orientation", "is not a quaternion [w, x, y, z]");
  double q[4];
  for (size_t k = 0; k < 4; ++k) {
    auto v = (*a)[k].value<double>();
    if (!v) r.fail("orientation", "element " + std::to_string(k) + " is not a number");
    q[k] = *v;
  }
  dem::Quat out(q[0], q[1], q[2], q[3]);
  if (out.norm() < 1e-12) r.fail("orientation", "is a zero quaternion");
  return out.normalized();
}

/// Inline mesh vertices: an array of [x, y, z] (file unit).
std::vector<Vec3> read_vertices(Reader& r) {
  const toml::node* n = r.get("vertices");
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->empty()) r.fail("vertices", "missing or not a non-empty array of [x, y, z]");
  std::vector<Vec3> out;
  for (size_t k = 0; k < a->size(); ++k) {
    const toml::array* v = (*a)[k].as_array();
    const std::string key = "vertices[" + std::to_string(k) + "]";
    if (!v || v->size() != 3) r.fail(key, "is not an array of 3 numbers");
    Vec3 x;
    for (size_t i = 0; i < 3; ++i) {
      auto c = (*v)[i].value<double>();
      if (!c || !std::isfinite(*c)) r.fail(key, "element " + std::to_string(i) + " is not a finite number");
      x[static_cast<int>(i)] = *c;
    }
    out.push_back(x);
  }
  return out;
}

/// Inline mesh triangles: an array of [i, j, k] vertex indices (0-based).
std::vector<std::array<int, 3>> read_triangles(Reader& r) {
  const toml::node* n = r.get("triangles");
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->empty()) r.fail("triangles", "missing or not a non-empty array of [i, j, k]");
  std::vector<std::array<int, 3>> out;
  for (size_t k = 0; k < a->size(); ++k) {
    const toml::array* t = (*a)[k].as_array();
    const std::string key = "triangles[" + std::to_string(k) + "]";
    if (!t || t->size() != 3) r.fail(key, "is not an array of 3 vertex indices");
    std::array<int, 3> tri{};
    for (size_t i = 0; i < 3; ++i) {
      auto c = (*t)[i].value<int64_t>();
      if (!c) r.fail(key, "element " + std::to_string(i) + " is not an integer");
      tri[i] = static_cast<int>(*c);
    }
    out.push_back(tri);
  }
  return out;
}

/// Where relative paths of a scenario start: its folder.
struct Paths {
  std::filesystem::path base;
  std::filesystem::path resolve(const std::string& p) const {
    std::filesystem::path q(p);
    return q.is_absolute() ? q : base / q;
  }
};

/// A number of [simulation] in `range` and finite: an infinite duration runs forever, and a NaN would
/// surface later as the fault of a value derived from it (the default intervals, the time step).
double finite_in(Reader& r, const std::string& key, double v, const support::Range& range, const std::string& unit,
                 const std::string& fix) {
  if (!std::isfinite(v))
    r.fail(key, "is " + support::num(v) + " " + unit + ", not a finite number; allowed range " + range.text(), fix);
  if (!range.contains(v)) r.fail(key, range.problem(v, unit), fix);
  return v;
}

void read_simulation(Reader& top, SimulationSpec& s) {
  auto sim = top.table("simulation");
  if (!sim) top.fail("simulation", "missing", "add a [simulation] table with at least duration");
  constexpr double inf = std::numeric_limits<double>::infinity();
  const support::Range positive{0.0, inf, true, true}, non_negative{0.0, inf, false, true};
  s.duration = finite_in(*sim, "duration", number(*sim, "duration"), positive, "s",
                         "give the simulated time in s, e.g. duration = 0.5");
  s.save_interval = finite_in(*sim, "save_interval", number(*sim, "save_interval", s.duration / 100.0), positive,
                              "s", "give the time between CSV rows in s (default: duration / 100)");
  s.snapshot_interval =
      finite_in(*sim, "snapshot_interval", number(*sim, "snapshot_interval", s.duration / 20.0), non_negative, "s",
                "give the time between snapshots in s, or 0 for none (default: duration / 20)");
  s.world.gravity = vec3(*sim, "gravity", Vec3(0.0, 0.0, -9.81));
  if (!s.world.gravity.allFinite())
    sim->fail("gravity", "holds a number that is not finite", "give the acceleration in m/s^2, e.g. [0, 0, -9.81]");
  s.world.skin = number(*sim, "skin", 0.0);
  s.world.time_step = number(*sim, "time_step", 0.0);
  s.world.rayleigh_fraction = number(*sim, "rayleigh_fraction", dem::kDefaultRayleighFraction);
  s.world.bond_step_fraction = number(*sim, "bond_step_fraction", dem::kBondStepFraction);
  s.world.force_time_step = boolean(*sim, "force_time_step", false);
  s.world.global_damping = number(*sim, "global_damping", 0.0);
  s.world.max_overlap_fraction = number(*sim, "max_overlap_fraction", 0.5);
  s.world.bond_formation_time = sim->number("bond_formation_time");
  s.world.track_energy = boolean(*sim, "track_energy", true);
  const std::string bc = string(*sim, "bonded_contact", "parallel");
  if (bc == "none")
    s.world.bonded_contact = dem::BondedContact::none;
  else if (bc != "parallel")
    sim->fail("bonded_contact", "is '" + bc + "'", "write \"parallel\" (the contact acts beside a bond) or \"none\"");
  s.threads = static_cast<int>(integer(*sim, "threads", 0));
  finish(*sim);
}

/// [[materials]], [default_interaction] and [[interactions]].
void read_materials(Reader& top, ScenarioSpec& spec) {
  for (Reader& m : tables(top, "materials")) {
    Material mat;
    mat.name = string(m, "name");
    mat.density = number(m, "density");
    mat.youngs_modulus = number(m, "youngs_modulus");
    mat.poisson_ratio = number(m, "poisson_ratio");
    finish(m);
    spec.materials.push_back(mat);
  }
  if (auto d = top.table("default_interaction")) {
    spec.default_interaction = read_interaction(*d);
    finish(*d);
  }
  int k = 0;
  for (Reader& r : tables(top, "interactions")) {
    InteractionSpec is;
    const toml::array* a = r.get("materials") ? r.get("materials")->as_array() : nullptr;
    if (!a || a->size() != 2 || !(*a)[0].value<std::string>() || !(*a)[1].value<std::string>())
      r.fail("materials", "is not a pair of material names", "write materials = [\"soil\", \"steel\"]");
    is.material_a = *(*a)[0].value<std::string>();
    is.material_b = *(*a)[1].value<std::string>();
    is.params = read_interaction(r);
    is.where = top.file() + ": interactions[" + std::to_string(k++) + "]";
    finish(r);
    spec.interactions.push_back(is);
  }
}

/// model_files and [[clump_templates]].
void read_templates(Reader& top, const Paths& paths, ScenarioSpec& spec) {
  if (top.has("model_files")) {
    const toml::array* a = top.get("model_files")->as_array();
    if (!a) top.fail("model_files", "is not an array of paths");
    for (const auto& n : *a) {
      auto s = n.value<std::string>();
      if (!s) top.fail("model_files", "holds a non-string");
      spec.model_files.push_back(paths.resolve(*s));
    }
  }
  for (Reader& t : tables(top, "clump_templates")) {
    ClumpTemplate ct;
    ct.name = string(t, "name");
    ct.material = string(t, "material", std::string());
    for (Reader& s : tables(t, "spheres")) {
      TemplateSphere ts;
      ts.center = vec3(s, "center");
      ts.radius = number(s, "radius");
      finish(s);
      ct.spheres.push_back(ts);
    }
    if (ct.spheres.empty()) t.fail("spheres", "missing or empty", "give at least one [[clump_templates.spheres]]");
    ct.mass = number(t, "mass", 0.0);  // 0: computed from the spheres (build_world)
    if (t.has("inertia")) {
      const toml::array* a = t.get("inertia")->as_array();
      if (!a || (a->size() != 3 && a->size() != 9)) t.fail("inertia", "is not 3 principal moments or 9 tensor entries");
      std::vector<double> v;
      for (const auto& n : *a) {
        auto x = n.value<double>();
        if (!x) t.fail("inertia", "holds a non-number");
        v.push_back(*x);
      }
      if (v.size() == 3)
        ct.inertia = Vec3(v[0], v[1], v[2]).asDiagonal();
      else
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) ct.inertia(r, c) = v[static_cast<size_t>(3 * r + c)];
    }
    finish(t);
    spec.templates.push_back(ct);
  }
}

/// [[particles]], [[block_fill]] and [[random_fill]].
void read_spheres(Reader& top, ScenarioSpec& spec) {
  const std::string& file = top.file();
  for (Reader& p : tables(top, "particles")) {
    SphereSpec s;
    s.where = file + ": " + p.path();
    s.material = string(p, "material");
    s.radius = number(p, "radius");
    s.position = vec3(p, "position");
    s.velocity = vec3(p, "velocity", Vec3::Zero());
    s.angular_velocity = vec3(p, "angular_velocity", Vec3::Zero());
    s.contact_radius = p.number("contact_radius");
    s.prescribed = boolean(p, "prescribed", false);
    s.external_force = vec3(p, "external_force", Vec3::Zero());
    finish(p);
    spec.spheres.push_back(s);
  }
  for (Reader& b : tables(top, "block_fill")) {
    BlockFillSpec s;
    s.where = file + ": " + b.path();
    s.material = string(b, "material");
    s.radius = number(b, "radius");
    s.min = vec3(b, "min");
    s.max = vec3(b, "max");
    s.spacing = number(b, "spacing", 2.02 * s.radius);
    s.velocity = vec3(b, "velocity", Vec3::Zero());
    s.contact_radius_scale = b.number("contact_radius_scale");
    finish(b);
    spec.blocks.push_back(s);
  }
  for (Reader& b : tables(top, "random_fill")) {
    RandomFillSpec s;
    s.where = file + ": " + b.path();
    s.material = string(b, "material");
    s.count = static_cast<int>(integer(b, "count"));
    s.radius_min = number(b, "radius_min");
    s.radius_max = number(b, "radius_max", s.radius_min);
    s.min = vec3(b, "min");
    s.max = vec3(b, "max");
    s.seed = static_cast<unsigned long long>(integer(b, "seed", 1));
    s.contact_radius_scale = b.number("contact_radius_scale");
    finish(b);
    spec.random_fills.push_back(s);
  }
}

/// [[particle_file]], [[clumps]] and [[bonds]].
void read_bodies(Reader& top, const Paths& paths, ScenarioSpec& spec) {
  const std::string& file = top.file();
  for (Reader& f : tables(top, "particle_file")) {
    ParticleFileSpec s;
    s.where = file + ": " + f.path();
    s.path = paths.resolve(string(f, "path"));
    const std::string format = string(f, "format", std::string("lammps_granular"));
    if (format != "lammps_granular") f.fail("format", "unknown format '" + format + "'", "use \"lammps_granular\"");
    s.material = string(f, "material");
    s.sort_spatially = boolean(f, "sort_spatially", true);
    s.contact_radius_scale = f.number("contact_radius_scale");
    finish(f);
    spec.particle_files.push_back(s);
  }
  for (Reader& c : tables(top, "clumps")) {
    ClumpSpec s;
    s.where = file + ": " + c.path();
    s.template_name = string(c, "template");
    s.material = string(c, "material", std::string());
    s.position = vec3(c, "position");
    s.orientation = read_orientation(c);
    s.velocity = vec3(c, "velocity", Vec3::Zero());
    s.angular_velocity = vec3(c, "angular_velocity", Vec3::Zero());
    s.contact_radius_scale = c.number("contact_radius_scale");
    finish(c);
    spec.clumps.push_back(s);
  }
  for (Reader& b : tables(top, "bonds")) {
    BondSpec s;
    s.where = file + ": " + b.path();
    s.i = static_cast<int>(integer(b, "i"));
    s.j = static_cast<int>(integer(b, "j"));
    finish(b);
    spec.bonds.push_back(s);
  }
}

/// A trough: five planes of an open-top box (x, y walls and a floor, normals pointing inwards).
void read_trough(Reader& g, const GeometrySpec& s, const std::string& name, ScenarioSpec& spec) {
  const Vec3 lo = vec3(g, "min"), hi = vec3(g, "max");
  const std::string n = name.empty() ? "trough" : name;
  const std::array<std::pair<const char*, std::pair<Vec3, Vec3>>, 5> planes = {{
      {"_xlo", {lo, Vec3::UnitX()}},
      {"_xhi", {hi, -Vec3::UnitX()}},
      {"_ylo", {lo, Vec3::UnitY()}},
      {"_yhi", {hi, -Vec3::UnitY()}},
      {"_floor", {lo, Vec3::UnitZ()}},
  }};
  finish(g);
  for (const auto& [suffix, pn] : planes) {
    GeometrySpec p = s;
    p.def.name = n + suffix;
    p.def.kind = GeometryKind::plane;
    p.def.point = pn.first;
    p.def.normal = pn.second;
    spec.geometries.push_back(p);
  }
}

/// The triangles of a mesh geometry: a file or inline vertices and triangles.
MeshSpec read_mesh(Reader& g, const Paths& paths) {
  MeshSpec m;
  m.scale = number(g, "scale", 1.0);
  if (!(m.scale > 0.0) || !std::isfinite(m.scale))
    g.fail("scale", "must be > 0 (metres per file unit)", "use 0.001 for a file in millimetres");
  m.orientation = read_orientation(g);
  const bool inline_mesh = g.has("vertices") || g.has("triangles");
  if (g.has("file")) {
    if (inline_mesh) g.fail("file", "given together with vertices/triangles", "use one of the two");
    m.file = paths.resolve(string(g, "file"));
  } else if (inline_mesh) {
    m.vertices = read_vertices(g);
    m.triangles = read_triangles(g);
  } else {
    g.fail("file", "missing",
           "give file = \"plate.stl\" or inline vertices = [[x, y, z], ...] and "
           "triangles = [[0, 1, 2], ...]");
  }
  return m;
}

/// A geometry's [servo] table.
std::optional<dem::Servo> read_servo(Reader& g) {
  auto sv = g.table("servo");
  if (!sv) return std::nullopt;
  dem::Servo servo;
  servo.direction = vec3(*sv, "direction");
  if (servo.direction.norm() < 1e-12) sv->fail("direction", "is a zero vector");
  servo.direction.normalize();
  servo.target_force = number(*sv, "target_force");
  servo.gain = number(*sv, "gain");
  servo.max_speed = number(*sv, "max_speed");
  servo.t_start = number(*sv, "t_start", 0.0);
  servo.t_end = number(*sv, "t_end", 1e300);
  if (!(servo.gain > 0.0)) sv->fail("gain", "must be > 0 m/(s N)");
  if (!(servo.max_speed > 0.0)) sv->fail("max_speed", "must be > 0 m/s");
  finish(*sv);
  return servo;
}

/// One [[geometries]] entry (a trough becomes five planes).
void read_geometry(Reader& g, const Paths& paths, ScenarioSpec& spec) {
  GeometrySpec s;
  s.where = g.file() + ": " + g.path();
  const std::string type = string(g, "type");
  s.material = string(g, "material");
  const std::string name = string(g, "name", std::string());
  if (type == "trough") return read_trough(g, s, name, spec);
  s.def.name = name.empty() ? "geometry" + std::to_string(spec.geometries.size()) : name;
  if (type == "plane") {
    s.def.kind = GeometryKind::plane;
    s.def.point = vec3(g, "point");
    s.def.normal = vec3(g, "normal");
    if (s.def.normal.norm() < 1e-12) g.fail("normal", "is a zero vector");
  } else if (type == "box") {
    s.def.kind = GeometryKind::box;
    s.def.point = vec3(g, "center");
    const Vec3 size = vec3(g, "size");
    if (!(size.minCoeff() > 0.0)) g.fail("size", "has a side <= 0 m; allowed range (0, inf)");
    s.def.half_extents = 0.5 * size;
    s.def.axes = read_orientation(g).toRotationMatrix();
  } else if (type == "mesh") {
    s.def.kind = GeometryKind::mesh;
    s.def.point = vec3(g, "position", Vec3::Zero());
    s.mesh = read_mesh(g, paths);
  } else {
    g.fail("type", "unknown geometry type '" + type + "'", "use \"plane\", \"box\", \"mesh\" or \"trough\"");
  }
  s.def.velocity_profile = read_profile(g);
  s.def.servo = read_servo(g);
  finish(g);
  spec.geometries.push_back(s);
}

void read_monitors(Reader& top, ScenarioSpec& spec) {
  for (Reader& m : tables(top, "velocity_monitors")) {
    VelocityMonitorSpec s;
    s.where = top.file() + ": " + m.path();
    s.name = string(m, "name");
    s.geometry = string(m, "geometry");
    s.group_material = string(m, "group_material");
    s.axis = vec3(m, "axis", Vec3::UnitZ()).normalized();
    finish(m);
    spec.velocity_monitors.push_back(s);
  }
}

}  // namespace

ScenarioSpec parse_scenario_text(const std::string& text, const std::filesystem::path& source) {
  const std::string file = source.string();
  const toml::table root = support::parse_toml_text(text, file, "", "fix the TOML syntax");
  ScenarioSpec spec;
  spec.source = source;
  const Paths paths{source.has_parent_path() ? source.parent_path() : std::filesystem::path(".")};
  Reader top(root, "", file);
  read_simulation(top, spec.simulation);
  read_materials(top, spec);
  read_templates(top, paths, spec);
  read_spheres(top, spec);
  read_bodies(top, paths, spec);
  for (Reader& g : tables(top, "geometries")) read_geometry(g, paths, spec);
  read_monitors(top, spec);
  finish(top);
  return spec;
}

ScenarioSpec parse_scenario_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot be opened", "check the path");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario_text(ss.str(), file);
}

}  // namespace plantdem::scenario
