// The scenario file format (TOML, docs/scenario-format.md) -> ScenarioSpec. The only code that knows
// the format. Unknown keys are errors: a misspelt key silently ignored is a wrong simulation.
#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "solver/error.hpp"
#include "solver/scenario/scenario.hpp"
#include "solver/timestep.hpp"

namespace plantdem::scenario {

namespace {

using dem::GeometryKind;

/// A table being read: remembers which keys were used so the rest can be reported as unknown.
class Reader {
 public:
  Reader(const toml::table& t, std::string path, std::string file) : t_(t), path_(std::move(path)), file_(std::move(file)) {}

  std::string where(const std::string& key) const {
    return file_ + ": " + (path_.empty() ? key : path_ + "." + key);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& problem, const std::string& fix = "") const {
    throw InputError(where(key), problem, fix);
  }
  bool has(const std::string& key) {
    used_.insert(key);
    return t_.contains(key);
  }
  const toml::node* node(const std::string& key) {
    used_.insert(key);
    return t_.get(key);
  }

  double number(const std::string& key, std::optional<double> def = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (def) return *def;
      fail(key, "missing", "this key is required (a number)");
    }
    if (auto v = n->value<double>()) return *v;
    fail(key, "is not a number");
  }
  std::optional<double> opt_number(const std::string& key) {
    if (!has(key)) return std::nullopt;
    return number(key);
  }
  long integer(const std::string& key, std::optional<long> def = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (def) return *def;
      fail(key, "missing", "this key is required (an integer)");
    }
    if (auto v = n->value<int64_t>()) return static_cast<long>(*v);
    fail(key, "is not an integer");
  }
  bool boolean(const std::string& key, bool def) {
    const toml::node* n = node(key);
    if (!n) return def;
    if (auto v = n->value<bool>()) return *v;
    fail(key, "is not true or false");
  }
  std::string string(const std::string& key, std::optional<std::string> def = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (def) return *def;
      fail(key, "missing", "this key is required (a string)");
    }
    if (auto v = n->value<std::string>()) return *v;
    fail(key, "is not a string");
  }
  Vec3 vec3(const std::string& key, std::optional<Vec3> def = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (def) return *def;
      fail(key, "missing", "this key is required (an array of 3 numbers)");
    }
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(key, "is not an array of 3 numbers");
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      auto x = (*a)[static_cast<size_t>(k)].value<double>();
      if (!x) fail(key, "element " + std::to_string(k) + " is not a number");
      v[k] = *x;
    }
    return v;
  }
  /// Sub-table (optional).
  std::optional<Reader> table(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::table* t = n->as_table();
    if (!t) fail(key, "is not a table");
    return Reader(*t, path_.empty() ? key : path_ + "." + key, file_);
  }
  /// Array of tables (optional, empty when absent).
  std::vector<Reader> tables(const std::string& key) {
    std::vector<Reader> out;
    const toml::node* n = node(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "is not an array of tables", "write [[" + key + "]] sections");
    for (size_t k = 0; k < a->size(); ++k) {
      const toml::table* t = (*a)[k].as_table();
      const std::string p = (path_.empty() ? key : path_ + "." + key) + "[" + std::to_string(k) + "]";
      if (!t) throw InputError(file_ + ": " + p, "is not a table", "");
      out.emplace_back(*t, p, file_);
    }
    return out;
  }
  const toml::node* raw(const std::string& key) { return node(key); }
  /// Rejects keys nobody read.
  void finish() const {
    for (const auto& [k, v] : t_)
      if (!used_.count(std::string(k.str())))
        throw InputError(where(std::string(k.str())), "unknown key", "check the spelling against docs/scenario-format.md");
  }
  const std::string& path() const { return path_; }

 private:
  const toml::table& t_;
  std::string path_, file_;
  std::set<std::string> used_;
};

dem::InteractionParams read_interaction(Reader& r) {
  dem::InteractionParams p;
  const std::string law = r.string("law", std::string("hertz_mindlin"));
  const auto l = dem::contact_law_from_name(law);
  if (!l) {
    std::string names;
    for (const auto& e : dem::kContactLaws) names += (names.empty() ? "" : ", ") + std::string(e.name);
    r.fail("law", "unknown contact law '" + law + "'", "use one of: " + names);
  }
  p.law = *l;
  p.restitution = r.number("restitution");
  p.static_friction = r.number("static_friction");
  p.rolling_friction = r.number("rolling_friction", 0.0);
  p.surface_energy = r.number("surface_energy", 0.0);
  if (auto b = r.table("bond")) {
    dem::BondParams bp;
    bp.normal_stiffness = b->number("normal_stiffness");
    bp.shear_stiffness = b->number("shear_stiffness", bp.normal_stiffness);
    bp.critical_normal_stress = b->number("critical_normal_stress");
    bp.critical_shear_stress = b->number("critical_shear_stress", bp.critical_normal_stress);
    bp.radius = b->opt_number("radius");
    b->finish();
    p.bond = bp;
  }
  return p;
}

std::vector<dem::VelocityKey> read_profile(Reader& r) {
  std::vector<dem::VelocityKey> keys;
  for (Reader& k : r.tables("velocity_profile")) {
    dem::VelocityKey key;
    key.t_start = k.number("t_start");
    key.velocity = k.vec3("velocity");
    k.finish();
    keys.push_back(key);
  }
  if (r.has("velocity")) {
    if (!keys.empty()) r.fail("velocity", "given together with velocity_profile", "use one of the two");
    keys.push_back({0.0, r.vec3("velocity")});
  }
  for (size_t k = 1; k < keys.size(); ++k)
    if (keys[k].t_start < keys[k - 1].t_start)
      r.fail("velocity_profile", "t_start values are not ascending", "sort the profile by time");
  return keys;
}

dem::Quat read_orientation(Reader& r) {
  if (!r.has("orientation")) return dem::Quat::Identity();
  const toml::array* a = r.raw("orientation")->as_array();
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
  const toml::node* n = r.raw("vertices");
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
  const toml::node* n = r.raw("triangles");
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

}  // namespace

ScenarioSpec parse_scenario_text(const std::string& text, const std::filesystem::path& source) {
  const std::string file = source.string();
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << file << ":" << e.source().begin.line;
    throw InputError(where.str(), std::string(e.description()), "fix the TOML syntax");
  }
  ScenarioSpec spec;
  spec.source = source;
  const std::filesystem::path base = source.has_parent_path() ? source.parent_path() : std::filesystem::path(".");
  auto resolve = [&](const std::string& p) {
    std::filesystem::path q(p);
    return q.is_absolute() ? q : base / q;
  };
  Reader top(root, "", file);

  // [simulation]
  {
    auto sim = top.table("simulation");
    if (!sim) top.fail("simulation", "missing", "add a [simulation] table with at least duration");
    SimulationSpec& s = spec.simulation;
    s.duration = sim->number("duration");
    s.save_interval = sim->number("save_interval", s.duration / 100.0);
    s.snapshot_interval = sim->number("snapshot_interval", s.duration / 20.0);
    s.world.gravity = sim->vec3("gravity", Vec3(0.0, 0.0, -9.81));
    s.world.skin = sim->number("skin", 0.0);
    s.world.time_step = sim->number("time_step", 0.0);
    s.world.rayleigh_fraction = sim->number("rayleigh_fraction", dem::kDefaultRayleighFraction);
    s.world.bond_step_fraction = sim->number("bond_step_fraction", dem::kBondStepFraction);
    s.world.force_time_step = sim->boolean("force_time_step", false);
    s.world.global_damping = sim->number("global_damping", 0.0);
    s.world.max_overlap_fraction = sim->number("max_overlap_fraction", 0.5);
    s.world.bond_formation_time = sim->opt_number("bond_formation_time");
    s.world.track_energy = sim->boolean("track_energy", true);
    s.threads = static_cast<int>(sim->integer("threads", 0));
    sim->finish();
  }
  for (Reader& m : top.tables("materials")) {
    Material mat;
    mat.name = m.string("name");
    mat.density = m.number("density");
    mat.youngs_modulus = m.number("youngs_modulus");
    mat.poisson_ratio = m.number("poisson_ratio");
    m.finish();
    spec.materials.push_back(mat);
  }
  if (auto d = top.table("default_interaction")) {
    spec.default_interaction = read_interaction(*d);
    d->finish();
  }
  {
    int k = 0;
    for (Reader& r : top.tables("interactions")) {
      InteractionSpec is;
      const toml::array* a = r.raw("materials") ? r.raw("materials")->as_array() : nullptr;
      if (!a || a->size() != 2 || !(*a)[0].value<std::string>() || !(*a)[1].value<std::string>())
        r.fail("materials", "is not a pair of material names", "write materials = [\"soil\", \"steel\"]");
      is.material_a = *(*a)[0].value<std::string>();
      is.material_b = *(*a)[1].value<std::string>();
      is.params = read_interaction(r);
      is.where = file + ": interactions[" + std::to_string(k++) + "]";
      r.finish();
      spec.interactions.push_back(is);
    }
  }
  if (top.has("model_files")) {
    const toml::array* a = top.raw("model_files")->as_array();
    if (!a) top.fail("model_files", "is not an array of paths");
    for (const auto& n : *a) {
      auto s = n.value<std::string>();
      if (!s) top.fail("model_files", "holds a non-string");
      spec.model_files.push_back(resolve(*s));
    }
  }
  for (Reader& t : top.tables("clump_templates")) {
    ClumpTemplate ct;
    ct.name = t.string("name");
    ct.material = t.string("material", std::string());
    for (Reader& s : t.tables("spheres")) {
      TemplateSphere ts;
      ts.center = s.vec3("center");
      ts.radius = s.number("radius");
      s.finish();
      ct.spheres.push_back(ts);
    }
    if (ct.spheres.empty()) t.fail("spheres", "missing or empty", "give at least one [[clump_templates.spheres]]");
    ct.mass = t.number("mass", 0.0);  // 0: computed from the spheres (build_world)
    if (t.has("inertia")) {
      const toml::array* a = t.raw("inertia")->as_array();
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
    t.finish();
    spec.templates.push_back(ct);
  }
  for (Reader& p : top.tables("particles")) {
    SphereSpec s;
    s.where = file + ": " + p.path();
    s.material = p.string("material");
    s.radius = p.number("radius");
    s.position = p.vec3("position");
    s.velocity = p.vec3("velocity", Vec3::Zero());
    s.angular_velocity = p.vec3("angular_velocity", Vec3::Zero());
    s.contact_radius = p.opt_number("contact_radius");
    s.prescribed = p.boolean("prescribed", false);
    s.external_force = p.vec3("external_force", Vec3::Zero());
    p.finish();
    spec.spheres.push_back(s);
  }
  for (Reader& b : top.tables("block_fill")) {
    BlockFillSpec s;
    s.where = file + ": " + b.path();
    s.material = b.string("material");
    s.radius = b.number("radius");
    s.min = b.vec3("min");
    s.max = b.vec3("max");
    s.spacing = b.number("spacing", 2.02 * s.radius);
    s.velocity = b.vec3("velocity", Vec3::Zero());
    s.contact_radius_scale = b.opt_number("contact_radius_scale");
    b.finish();
    spec.blocks.push_back(s);
  }
  for (Reader& b : top.tables("random_fill")) {
    RandomFillSpec s;
    s.where = file + ": " + b.path();
    s.material = b.string("material");
    s.count = static_cast<int>(b.integer("count"));
    s.radius_min = b.number("radius_min");
    s.radius_max = b.number("radius_max", s.radius_min);
    s.min = b.vec3("min");
    s.max = b.vec3("max");
    s.seed = static_cast<unsigned long long>(b.integer("seed", 1));
    s.contact_radius_scale = b.opt_number("contact_radius_scale");
    b.finish();
    spec.random_fills.push_back(s);
  }
  for (Reader& f : top.tables("particle_file")) {
    ParticleFileSpec s;
    s.where = file + ": " + f.path();
    s.path = resolve(f.string("path"));
    const std::string format = f.string("format", std::string("lammps_granular"));
    if (format != "lammps_granular") f.fail("format", "unknown format '" + format + "'", "use \"lammps_granular\"");
    s.material = f.string("material");
    s.sort_spatially = f.boolean("sort_spatially", true);
    s.contact_radius_scale = f.opt_number("contact_radius_scale");
    f.finish();
    spec.particle_files.push_back(s);
  }
  for (Reader& c : top.tables("clumps")) {
    ClumpSpec s;
    s.where = file + ": " + c.path();
    s.template_name = c.string("template");
    s.material = c.string("material", std::string());
    s.position = c.vec3("position");
    s.orientation = read_orientation(c);
    s.velocity = c.vec3("velocity", Vec3::Zero());
    s.angular_velocity = c.vec3("angular_velocity", Vec3::Zero());
    s.contact_radius_scale = c.opt_number("contact_radius_scale");
    c.finish();
    spec.clumps.push_back(s);
  }
  for (Reader& b : top.tables("bonds")) {
    BondSpec s;
    s.where = file + ": " + b.path();
    s.i = static_cast<int>(b.integer("i"));
    s.j = static_cast<int>(b.integer("j"));
    b.finish();
    spec.bonds.push_back(s);
  }
  for (Reader& g : top.tables("geometries")) {
    GeometrySpec s;
    s.where = file + ": " + g.path();
    const std::string type = g.string("type");
    s.material = g.string("material");
    const std::string name = g.string("name", std::string());
    if (type == "trough") {
      // Five planes of an open-top box: x, y walls and a floor, normals pointing inwards.
      const Vec3 lo = g.vec3("min"), hi = g.vec3("max");
      const std::string n = name.empty() ? "trough" : name;
      const std::array<std::pair<const char*, std::pair<Vec3, Vec3>>, 5> planes = {{
          {"_xlo", {lo, Vec3::UnitX()}}, {"_xhi", {hi, -Vec3::UnitX()}},
          {"_ylo", {lo, Vec3::UnitY()}}, {"_yhi", {hi, -Vec3::UnitY()}},
          {"_floor", {lo, Vec3::UnitZ()}},
      }};
      g.finish();
      for (const auto& [suffix, pn] : planes) {
        GeometrySpec p = s;
        p.def.name = n + suffix;
        p.def.kind = GeometryKind::plane;
        p.def.point = pn.first;
        p.def.normal = pn.second;
        spec.geometries.push_back(p);
      }
      continue;
    }
    s.def.name = name.empty() ? "geometry" + std::to_string(spec.geometries.size()) : name;
    if (type == "plane") {
      s.def.kind = GeometryKind::plane;
      s.def.point = g.vec3("point");
      s.def.normal = g.vec3("normal");
      if (s.def.normal.norm() < 1e-12) g.fail("normal", "is a zero vector");
    } else if (type == "box") {
      s.def.kind = GeometryKind::box;
      s.def.point = g.vec3("center");
      const Vec3 size = g.vec3("size");
      if (!(size.minCoeff() > 0.0)) g.fail("size", "has a side <= 0 m; allowed range (0, inf)");
      s.def.half_extents = 0.5 * size;
      s.def.axes = read_orientation(g).toRotationMatrix();
    } else if (type == "mesh") {
      s.def.kind = GeometryKind::mesh;
      s.def.point = g.vec3("position", Vec3::Zero());
      MeshSpec m;
      m.scale = g.number("scale", 1.0);
      if (!(m.scale > 0.0) || !std::isfinite(m.scale))
        g.fail("scale", "must be > 0 (metres per file unit)", "use 0.001 for a file in millimetres");
      m.orientation = read_orientation(g);
      const bool inline_mesh = g.has("vertices") || g.has("triangles");
      if (g.has("file")) {
        if (inline_mesh) g.fail("file", "given together with vertices/triangles", "use one of the two");
        m.file = resolve(g.string("file"));
      } else if (inline_mesh) {
        m.vertices = read_vertices(g);
        m.triangles = read_triangles(g);
      } else {
        g.fail("file", "missing", "give file = \"plate.stl\" or inline vertices = [[x, y, z], ...] and "
               "triangles = [[0, 1, 2], ...]");
      }
      s.mesh = m;
    } else {
      g.fail("type", "unknown geometry type '" + type + "'", "use \"plane\", \"box\", \"mesh\" or \"trough\"");
    }
    s.def.velocity_profile = read_profile(g);
    if (auto sv = g.table("servo")) {
      dem::Servo servo;
      servo.direction = sv->vec3("direction");
      if (servo.direction.norm() < 1e-12) sv->fail("direction", "is a zero vector");
      servo.direction.normalize();
      servo.target_force = sv->number("target_force");
      servo.gain = sv->number("gain");
      servo.max_speed = sv->number("max_speed");
      servo.t_start = sv->number("t_start", 0.0);
      servo.t_end = sv->number("t_end", 1e300);
      if (!(servo.gain > 0.0)) sv->fail("gain", "must be > 0 m/(s N)");
      if (!(servo.max_speed > 0.0)) sv->fail("max_speed", "must be > 0 m/s");
      sv->finish();
      s.def.servo = servo;
    }
    g.finish();
    spec.geometries.push_back(s);
  }
  for (Reader& m : top.tables("velocity_monitors")) {
    VelocityMonitorSpec s;
    s.where = file + ": " + m.path();
    s.name = m.string("name");
    s.geometry = m.string("geometry");
    s.group_material = m.string("group_material");
    s.axis = m.vec3("axis", Vec3::UnitZ()).normalized();
    m.finish();
    spec.velocity_monitors.push_back(s);
  }
  top.finish();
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
