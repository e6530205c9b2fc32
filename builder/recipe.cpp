// The recipe and library parsers: the only code that knows the TOML format (docs/recipe-format.md).
//
// Rationale.
// - Units are converted at the door: every key carries its unit in its name (_mm, _cm, _deg, _percent,
//   _g, _kg_m3, _pa, _n_m3) and the structs hold SI.
// - Every table is read through a strict TOML table that records the keys it was asked for; whatever
//   remains is an unknown key, reported with its line. A typo therefore never silently falls back to a
//   default.
// - Every error names "FILE:LINE" of the offending key (toml++ keeps source regions). A library applies
//   its [vary] values to a fresh parse of the base recipe; copied TOML nodes lose their source region,
//   so the library passes the line of each varied value alongside, and errors caused by a varied value
//   name the library file's line.
// - Defaults are the paper's where it gives numbers (Tables 1 and 2, moisture contents, corm sizes, the
//   calibrated bond set X1, X2); the rest is marked "assumption".
#include "builder/recipe.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <sstream>

#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "support/toml_strict.hpp"

namespace plantdem::builder {

namespace fs = std::filesystem;
using support::exact;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Where errors point: the file being read and, for values a library put in, their own lines.
struct Context {
  std::string file;                                   ///< as given
  fs::path dir;                                       ///< folder that relative paths start from
  std::map<std::string, std::string> override_where;  ///< dotted key -> "library.toml:LINE"
};

/// One TOML table of a recipe or library: errors name "FILE:LINE" of the key, or the library's line for
/// a value the library put in.
using Section = support::TomlTable;

Section root_section(const toml::table& t, const Context& c) {
  Section s(t, "", c.file, support::TomlPlace::line);
  s.set_places(&c.override_where);
  return s;
}

std::optional<double> opt_num(Section& s, const std::string& key) {
  return s.number(key, "'" + s.dotted(key) + "' must be a number", "write e.g. " + key + " = 1.0");
}
/// The value times `to_si`, or `def_si` when absent.
double num(Section& s, const std::string& key, double def_si, double to_si) {
  const auto v = opt_num(s, key);
  return v ? *v * to_si : def_si;
}
int integer(Section& s, const std::string& key, int def) {
  const auto v =
      s.exact_integer(key, "'" + s.dotted(key) + "' must be an integer", "write e.g. " + key + " = 3");
  if (!v) return def;
  if (*v < -1000000000 || *v > 1000000000)
    s.fail(key, "'" + s.dotted(key) + "' is out of range", "give a smaller value");
  return static_cast<int>(*v);
}
/// A non-negative 64-bit integer seed (TOML integers are signed 64-bit).
std::uint64_t seed(Section& s, std::uint64_t def) {
  const std::string problem = "'" + s.dotted("seed") + "' must be a non-negative integer";
  const auto v = s.exact_integer("seed", problem, "write e.g. seed = 1");
  if (!v) return def;
  if (*v < 0) s.fail("seed", problem, "write e.g. seed = 1");
  return static_cast<std::uint64_t>(*v);
}
std::optional<std::string> opt_str(Section& s, const std::string& key) {
  return s.string(key, "'" + s.dotted(key) + "' must be a string", "write e.g. " + key + " = \"text\"");
}
std::optional<std::vector<double>> opt_nums(Section& s, const std::string& key, std::size_t count) {
  const std::string problem =
      "'" + s.dotted(key) + "' must be an array of " + std::to_string(count) + " numbers";
  const toml::array* a = s.array(key, problem, count);
  if (!a) return std::nullopt;
  std::vector<double> v;
  for (const auto& e : *a) {
    if (!e.is_number()) s.fail(key, problem);
    v.push_back(*e.value<double>());
  }
  return v;
}
std::optional<Section> table(Section& s, const std::string& key) {
  return s.table(key, "'" + s.dotted(key) + "' must be a table", "write [" + s.dotted(key) + "]");
}
std::vector<Section> tables(Section& s, const std::string& key) {
  const std::string problem = "'" + s.dotted(key) + "' must be an array of tables";
  const std::string fix = "write [[" + s.dotted(key) + "]] entries";
  // An empty array or one holding other values is not a list of [[key]] entries either.
  if (const toml::node* n = s.get(key); n && !(n->is_array() && n->as_array()->is_array_of_tables()))
    s.fail(key, problem, fix);
  return s.tables(key, problem, fix);
}

/// Unknown keys are errors: a misspelt key must not fall back to a default without a word.
void finish(const Section& s) {
  const std::vector<std::string> unknown = s.unknown_keys();
  if (unknown.empty()) return;
  std::string known;
  for (const auto& u : s.known_keys()) known += (known.empty() ? "" : ", ") + u;
  s.fail(
      unknown.front(),
      "unknown key '" + unknown.front() + "' in " + (s.path().empty() ? "the recipe" : "[" + s.path() + "]"),
      "known keys here: " + known);
}

void require(bool ok, Section& s, const std::string& key, const std::string& problem, const std::string& fix) {
  if (!ok) s.fail(key, problem, fix);
}

double positive(Section& s, const std::string& key, double def_si, double to_si) {
  const double v = num(s, key, def_si, to_si);
  require(std::isfinite(v) && v > 0.0, s, key, "'" + s.dotted(key) + "' must be positive", "give a value above 0");
  return v;
}

double percent(Section& s, const std::string& key, double def_fraction) {
  const double v = num(s, key, def_fraction, 0.01);
  require(v >= 0.0 && v <= 1.0, s, key,
          "'" + s.dotted(key) + "' is " + std::to_string(v * 100.0) + " %, a moisture content must be within 0-100 %",
          "give the moisture content in percent of the wet mass, e.g. 88.34");
  return v;
}

Material paper_material(const std::string& name) {
  // Paper Table 1. Petiole modulus: Table 1 prints 1.67e8 Pa, the text 16.69 MPa; Table 1's
  // value is the default and a recipe key.
  if (name == "corm") return {"corm", 1540.0, 5.30e6, 0.25};
  if (name == "petiole") return {"petiole", 1.13e3, 1.67e8, 0.4};
  if (name == "soil") return {"soil", 2.60e3, 7.50e7, 0.5};
  return {"steel", 7.80e3, 2.78e11, 0.3};  // "the device"
}
const std::vector<std::string> kMaterialNames = {"corm", "petiole", "soil", "steel"};

/// Paper Table 2; "Pseudostem-Corm" is the petiole material against the corm.
std::vector<Interaction> paper_interactions() {
  return {{"petiole", "steel", 0.1487, 0.6135, 0.3262}, {"petiole", "soil", 0.1128, 0.7054, 0.4107},
          {"petiole", "petiole", 0.3183, 0.5583, 0.4267}, {"petiole", "corm", 0.0891, 0.6073, 0.4896},
          {"corm", "steel", 0.2769, 0.2473, 0.3404},     {"corm", "soil", 0.2256, 0.4457, 0.293},
          {"corm", "corm", 0.3257, 0.7587, 0.6187},       {"soil", "soil", 0.1230, 0.3853, 0.2670}};
}

BondKind kind(const std::string& name, double stiffness, double strength) {
  // The paper calibrates with S_n = S_t and sigma_max = tau_max (section 2.3.1).
  return {name, stiffness, stiffness, strength, strength};
}

/// Paper defaults of petiole k (0-based) of a plant; beyond the paper's three, a generic petiole.
Petiole default_petiole(std::size_t k, std::size_t count) {
  Petiole p;
  p.name = "petiole_" + std::to_string(k + 1);
  // Assumption: heights, tilts and diameters are read off the paper's Figure 1D only roughly (it gives no
  // numbers); diameters grow from the bottom up, as the paper says of the measured means.
  static const double heights[3] = {0.35, 0.30, 0.25};
  static const double tilts[3] = {10.0, 15.0, 20.0};
  static const std::array<double, 4> diam[3] = {
      {0.024, 0.026, 0.028, 0.030}, {0.020, 0.022, 0.024, 0.026}, {0.016, 0.018, 0.020, 0.022}};
  if (k < 3) {
    p.height = heights[k];
    p.tilt = tilts[k] * kDeg;
    p.diameters = diam[k];
  } else {
    p.height = 0.30;
    p.tilt = 15.0 * kDeg;
    p.diameters = {0.022, 0.024, 0.026, 0.028};
  }
  p.azimuth = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(count);
  p.wall = 0.005;             // assumption: wall thickness h of eq 2, not printed in the paper
  p.particle_radius = 0.0025; // one sphere across the 5 mm wall
  p.leaf.height = p.height + 0.04;
  return p;
}

CormSource read_corm_source(Section& s, const Context& c, CormSource def, bool required) {
  CormSource out = def;
  const auto scan = opt_str(s, "scan");
  const auto model = opt_str(s, "model");
  const auto dims = opt_nums(s, "dims_mm", 3);
  const int given = int(scan.has_value()) + int(model.has_value()) + int(dims.has_value());
  if (given > 1) s.fail("", "[" + s.path() + "] gives more than one of scan, model, dims_mm", "keep exactly one");
  if (given == 1 || required) {
    out.scan.clear();
    out.model.clear();
    out.dims.setZero();
  }
  if (given == 0 && required)
    s.fail("", "[" + s.path() + "] names no corm", "give scan = \"...stl\", model = \"...h5\" or dims_mm = [l, w, h]");
  auto resolve = [&](const std::string& key, const std::string& v) {
    fs::path p(v);
    if (p.is_relative()) p = c.dir / p;
    p = p.lexically_normal();
    std::string why;  // a name too long for the file system is a bad path too, not a library error
    if (!exists_or_why(p, why))
      s.fail(key,
             (key == "scan" ? "scan '" : "model '") + v + "' not found (looked for " + p.string() + ")" +
                 (why.empty() ? "" : ": " + why),
             "check the path; relative paths start at the recipe's folder");
    return p;
  };
  if (scan) {
    out.scan = resolve("scan", *scan);
    out.where = s.where("scan");
  }
  if (model) {
    out.model = resolve("model", *model);
    out.where = s.where("model");
  }
  if (dims) {
    out.dims = Eigen::Vector3d((*dims)[0], (*dims)[1], (*dims)[2]) * 1e-3;
    require(out.dims.minCoeff() > 0.0, s, "dims_mm", "'" + s.dotted("dims_mm") + "' must be positive", "");
    out.where = s.where("dims_mm");
  }
  out.units = opt_str(s, "units").value_or(out.units);
  require(out.units == "mm" || out.units == "cm" || out.units == "m", s, "units",
          "'" + s.dotted("units") + "' is '" + out.units + "'", "use mm, cm or m");
  out.spheres = integer(s, "spheres", out.spheres);
  require(out.spheres >= 1 && out.spheres <= 10000, s, "spheres", "'" + s.dotted("spheres") + "' must be 1-10000", "");
  out.min_radius = num(s, "min_radius_mm", out.min_radius, 1e-3);
  require(out.min_radius >= 0.0, s, "min_radius_mm", "'" + s.dotted("min_radius_mm") + "' must not be negative", "");
  return out;
}

void read_bond_kind(Section& s, BondKind& k) {
  if (const auto v = opt_num(s, "stiffness_n_m3")) k.normal_stiffness = k.shear_stiffness = *v;
  if (const auto v = opt_num(s, "strength_pa")) k.normal_strength = k.shear_strength = *v;
  k.normal_stiffness = positive(s, "normal_stiffness_n_m3", k.normal_stiffness, 1.0);
  k.shear_stiffness = positive(s, "shear_stiffness_n_m3", k.shear_stiffness, 1.0);
  k.normal_strength = positive(s, "normal_strength_pa", k.normal_strength, 1.0);
  k.shear_strength = positive(s, "shear_strength_pa", k.shear_strength, 1.0);
  finish(s);
}

/// Per-petiole keys, shared by [petioles] (applies to every petiole) and [[petiole]] (one petiole).
struct PetioleKeys {
  std::optional<double> height, tilt, azimuth, wall, radius, leaf_height, leaf_mass, leaf_radius;
  std::optional<std::vector<double>> diameters;
  std::optional<int> leaf_particles;
  std::string where_height, where_leaf_height;

  void read(Section& s, bool with_azimuth) {
    if (s.has("height_cm")) where_height = s.where("height_cm");
    if (s.has("leaf_height_cm")) where_leaf_height = s.where("leaf_height_cm");
    auto pos = [&](const std::string& key, double to_si) -> std::optional<double> {
      const auto v = opt_num(s, key);
      if (v) require(*v > 0.0, s, key, "'" + s.dotted(key) + "' must be positive", "give a value above 0");
      return v ? std::optional<double>(*v * to_si) : std::nullopt;
    };
    height = pos("height_cm", 1e-2);
    leaf_height = pos("leaf_height_cm", 1e-2);
    wall = pos("wall_mm", 1e-3);
    radius = pos("particle_radius_mm", 1e-3);
    leaf_mass = pos("leaf_mass_g", 1e-3);
    leaf_radius = pos("leaf_particle_radius_mm", 1e-3);
    if (const auto t = opt_num(s, "tilt_deg")) {
      require(*t >= 0.0 && *t < 80.0, s, "tilt_deg", "'" + s.dotted("tilt_deg") + "' must be within 0-80 degrees",
              "a petiole rises from the pseudostem");
      tilt = *t * kDeg;
    }
    if (with_azimuth)
      if (const auto a = opt_num(s, "azimuth_deg")) azimuth = *a * kDeg;
    if (s.has("leaf_particles")) {
      leaf_particles = integer(s, "leaf_particles", 0);
      require(*leaf_particles >= 1 && *leaf_particles <= 1000, s, "leaf_particles",
              "'" + s.dotted("leaf_particles") + "' must be 1-1000", "");
    } else {
      integer(s, "leaf_particles", 0);
    }
    diameters = opt_nums(s, "diameters_mm", 4);
    if (diameters)
      for (auto& d : *diameters) {
        require(d > 0.0, s, "diameters_mm", "'" + s.dotted("diameters_mm") + "' must be positive", "");
        d *= 1e-3;
      }
  }
  void apply(Petiole& p, std::string& wh, std::string& wl) const {
    if (height) p.height = *height, wh = where_height;
    if (leaf_height) p.leaf.height = *leaf_height, wl = where_leaf_height;
    if (tilt) p.tilt = *tilt;
    if (azimuth) p.azimuth = *azimuth;
    if (wall) p.wall = *wall;
    if (radius) p.particle_radius = *radius;
    if (leaf_mass) p.leaf.mass = *leaf_mass;
    if (leaf_radius) p.leaf.particle_radius = *leaf_radius;
    if (leaf_particles) p.leaf.particles = *leaf_particles;
    if (diameters) std::copy(diameters->begin(), diameters->end(), p.diameters.begin());
  }
};

void read_materials(Section& m, PlantRecipe& r) {
  for (const auto& name : m.keys()) {
    bool known = false;
    for (const auto& k : kMaterialNames) known = known || k == name;
    if (!known) continue;  // reported by finish() below
    auto t = table(m, name);
    Material& mat = *std::find_if(r.materials.begin(), r.materials.end(),
                                  [&](const Material& x) { return x.name == name; });
    mat.density = positive(*t, "density_kg_m3", mat.density, 1.0);
    mat.youngs_modulus = positive(*t, "youngs_modulus_pa", mat.youngs_modulus, 1.0);
    mat.poisson_ratio = num(*t, "poisson_ratio", mat.poisson_ratio, 1.0);
    require(mat.poisson_ratio > -1.0 && mat.poisson_ratio <= 0.5, *t, "poisson_ratio",
            "'" + t->dotted("poisson_ratio") + "' must be in (-1, 0.5]", "");
    finish(*t);
  }
  finish(m);
}

void read_moisture(Section& m, PlantRecipe& r) {
  r.moisture.corm = percent(m, "corm_percent", r.moisture.corm);
  r.moisture.petiole = percent(m, "petiole_percent", r.moisture.petiole);
  r.moisture.soil = percent(m, "soil_percent", r.moisture.soil);
  r.moisture.water_density = positive(m, "water_density_kg_m3", r.moisture.water_density, 1.0);
  finish(m);
}

void read_interactions(Section& it, PlantRecipe& r) {
  for (const auto& key : it.keys()) {
    Interaction* found = nullptr;
    for (auto& x : r.interactions)
      if (key == x.material_a + "_" + x.material_b || key == x.material_b + "_" + x.material_a) found = &x;
    if (!found) {
      // A new pair of known materials is allowed; anything else is an unknown key (finish() below).
      for (const auto& a : kMaterialNames)
        for (const auto& b : kMaterialNames)
          if (!found && key == a + "_" + b) {
            r.interactions.push_back({a, b, 0.0, 0.0, 0.0});
            found = &r.interactions.back();
          }
      if (!found) continue;
    }
    auto t = table(it, key);
    found->restitution = num(*t, "restitution", found->restitution, 1.0);
    require(found->restitution > 0.0 && found->restitution <= 1.0, *t, "restitution",
            "'" + t->dotted("restitution") + "' must be in (0, 1]", "");
    found->static_friction = num(*t, "static_friction", found->static_friction, 1.0);
    found->rolling_friction = num(*t, "rolling_friction", found->rolling_friction, 1.0);
    require(found->static_friction >= 0.0 && found->rolling_friction >= 0.0, *t, "",
            "[" + t->path() + "]: friction coefficients must not be negative", "");
    finish(*t);
  }
  finish(it);
}

void read_bonds(Section& b, PlantRecipe& r) {
  if (auto t = table(b, "petiole_petiole")) read_bond_kind(*t, r.petiole_petiole);
  if (auto t = table(b, "pseudostem_corm")) read_bond_kind(*t, r.pseudostem_corm);
  if (auto t = table(b, "petiole_leaf")) read_bond_kind(*t, r.petiole_leaf);
  if (auto t = table(b, "sister_mother")) read_bond_kind(*t, r.sister_mother);
  finish(b);
}

void read_corm(Section& m, const Context& c, PlantRecipe& r) {
  r.mother = read_corm_source(m, c, r.mother, false);
  if (r.mother.where.empty() || r.mother.where == c.file) r.mother.where = m.where("");
  r.corm_exposed = num(m, "exposed_mm", r.corm_exposed, 1e-3);
  require(r.corm_exposed >= 0.0, m, "exposed_mm", "'corm.exposed_mm' must not be negative", "");
  finish(m);
}

void read_sisters(Section& s, const Context& c, PlantRecipe& r) {
  int k = 0;
  for (auto& t : tables(s, "sister_corms")) {
    SisterCorm sc;
    sc.name = opt_str(t, "name").value_or("sister_corm_" + std::to_string(++k));
    CormSource def;
    def.spheres = 12;
    sc.source = read_corm_source(t, c, def, true);
    sc.azimuth = num(t, "azimuth_deg", 180.0 * kDeg, kDeg);
    sc.tilt = num(t, "tilt_deg", 25.0 * kDeg, kDeg);
    require(sc.tilt >= 0.0 && sc.tilt < 90.0 * kDeg, t, "tilt_deg", "'" + t.dotted("tilt_deg") + "' must be 0-90", "");
    sc.height_offset = num(t, "height_offset_mm", -0.010, 1e-3);
    finish(t);
    r.sisters.push_back(sc);
  }
}

void read_pseudostem(Section& p, PlantRecipe& r) {
  r.pseudostem.diameter = positive(p, "diameter_mm", r.pseudostem.diameter, 1e-3);
  r.pseudostem.top_height = positive(p, "height_mm", r.pseudostem.top_height, 1e-3);
  r.pseudostem.particle_radius = positive(p, "particle_radius_mm", r.pseudostem.particle_radius, 1e-3);
  require(r.pseudostem.diameter >= 2.0 * r.pseudostem.particle_radius, p, "diameter_mm",
          "the pseudostem is narrower than one of its particles", "lower pseudostem.particle_radius_mm");
  require(r.pseudostem.top_height > r.corm_exposed, p, "height_mm",
          "the pseudostem top (" + std::to_string(r.pseudostem.top_height * 1e3) +
              " mm) is not above the corm top (" + std::to_string(r.corm_exposed * 1e3) +
              " mm above the soil)",
          "raise pseudostem.height_mm or lower corm.exposed_mm");
  finish(p);
}

/// A finished petiole against its leaf and the pseudostem. `wh` and `wl` are where its height and leaf
/// height were given (the file itself when neither was).
void check_petiole(const Petiole& p, const PlantRecipe& r, const Context& c, const std::string& wh,
                   const std::string& wl) {
  const std::string at = wl != c.file ? wl : (wh != c.file ? wh : p.where);
  if (p.height > p.leaf.height)
    throw InputError(at,
                     "petiole '" + p.name + "' is taller (" + std::to_string(p.height * 1e2) +
                         " cm) than its leaf height (" + std::to_string(p.leaf.height * 1e2) + " cm)",
                     "the leaf sits at the petiole's tip: give leaf_height_cm above height_cm");
  if (p.height == p.leaf.height)
    throw InputError(at,
                     "petiole '" + p.name + "' reaches its leaf height exactly, leaving no room for the leaf",
                     "give leaf_height_cm above height_cm");
  if (p.height <= r.pseudostem.top_height + 2.0 * p.particle_radius)
    throw InputError(wh != c.file ? wh : p.where,
                     "petiole '" + p.name + "' ends at " + std::to_string(p.height * 1e2) +
                         " cm, not above the pseudostem top (" +
                         std::to_string(r.pseudostem.top_height * 1e2) + " cm)",
                     "raise height_cm or lower pseudostem.height_mm");
  for (double d : p.diameters)
    if (2.0 * p.wall >= d)
      throw InputError(p.where,
                       "petiole '" + p.name + "': wall " + std::to_string(p.wall * 1e3) +
                           " mm is at least half its diameter " + std::to_string(d * 1e3) + " mm",
                       "thin the wall (wall_mm) or widen the petiole (diameters_mm)");
}

/// Petioles: paper defaults per petiole, then [petioles] (every petiole), then [[petiole]] entry k.
void read_petioles(Section& s, const Context& c, PlantRecipe& r) {
  PetioleKeys common;
  int count = 3;
  double diameter_scale = 1.0;
  std::string where_count = c.file;
  if (auto p = table(s, "petioles")) {
    count = integer(*p, "count", 3);
    where_count = p->has("count") ? p->where("count") : p->where("");
    require(count >= 1 && count <= 64, *p, "count", "'petioles.count' must be 1-64", "");
    diameter_scale = positive(*p, "diameter_scale", 1.0, 1.0);
    common.read(*p, false);
    finish(*p);
  }
  auto entries = tables(s, "petiole");
  std::vector<PetioleKeys> own(entries.size());
  std::vector<std::string> names(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    names[i] = opt_str(entries[i], "name").value_or("");
    own[i].read(entries[i], true);
    finish(entries[i]);
  }
  r.petioles.clear();
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
    Petiole p = default_petiole(i, static_cast<std::size_t>(count));
    std::string wh = c.file, wl = c.file;
    common.apply(p, wh, wl);
    if (!common.leaf_height) p.leaf.height = p.height + 0.04;  // assumption: the blade 4 cm above the tip
    p.where = where_count;
    if (i < entries.size()) {
      own[i].apply(p, wh, wl);
      if (!own[i].leaf_height && !common.leaf_height) p.leaf.height = p.height + 0.04;
      if (!names[i].empty()) p.name = names[i];
      p.where = entries[i].where("");
    }
    for (auto& d : p.diameters) d *= diameter_scale;
    check_petiole(p, r, c, wh, wl);
    r.petioles.push_back(p);
  }
}

PlantRecipe parse_table(const toml::table& root, const Context& c) {
  PlantRecipe r = paper_recipe();
  r.file = c.file;
  r.mother.where = c.file;
  Section s = root_section(root, c);
  r.name = opt_str(s, "name").value_or(r.name);
  r.seed = seed(s, r.seed);
  r.scale = positive(s, "scale", r.scale, 1.0);
  if (auto m = table(s, "materials")) read_materials(*m, r);
  if (auto m = table(s, "moisture")) read_moisture(*m, r);
  if (auto it = table(s, "interactions")) read_interactions(*it, r);
  if (auto b = table(s, "bonds")) read_bonds(*b, r);
  if (auto m = table(s, "corm")) read_corm(*m, c, r);
  read_sisters(s, c, r);
  if (auto p = table(s, "pseudostem")) read_pseudostem(*p, r);
  read_petioles(s, c, r);
  finish(s);
  return r;
}

toml::table parse_toml(const fs::path& file) {
  std::string why;
  if (!exists_or_why(file, why)) throw InputError(file.string(), why.empty() ? "no such file" : why, "check the path");
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(file.string() + ":" + std::to_string(e.source().begin.line),
                     "not valid TOML: " + std::string(e.description()), "fix the syntax at that line");
  }
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Sets a.b.c = value in `t`, creating tables on the way.
void set_dotted(toml::table& t, const std::string& dotted, const toml::node& value) {
  toml::table* cur = &t;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      value.visit([&](const auto& v) { cur->insert_or_assign(part, v); });
      return;
    }
    toml::node* n = cur->get(part);
    if (!n || !n->is_table()) {
      cur->insert_or_assign(part, toml::table{});
      n = cur->get(part);
    }
    cur = n->as_table();
    start = dot + 1;
  }
}

std::string value_text(const toml::node& n) {
  if (const auto s = n.value_exact<std::string>()) return *s;
  if (const auto d = n.value_exact<double>())
    return support::format_number("%.15g", *d);  // 0.9, not 0.90000000000000002
  std::ostringstream o;
  n.visit([&](const auto& v) { o << v; });
  return o.str();
}

}  // namespace

const Material& PlantRecipe::material(const std::string& n) const {
  for (const auto& m : materials)
    if (m.name == n) return m;
  throw InputError(file.string(), "no material '" + n + "'", "define [materials." + n + "]");
}

PlantRecipe paper_recipe() {
  PlantRecipe r;
  for (const auto& n : kMaterialNames) r.materials.push_back(paper_material(n));
  r.interactions = paper_interactions();
  // Calibrated petiole bond (paper 3.1.2 and eq 22 at x = 6.375): X1 = 8.15e9 N/m^3, X2 = 1.22e9 Pa.
  r.petiole_petiole = kind("petiole_petiole", 8.15e9, 1.22e9);
  // Assumption: the paper calibrates no separate pseudostem-corm or petiole-leaf bond (its abstract's
  // "pseudostem-corm" numbers are X2 and X4 with their labels swapped); both take the petiole bond, so
  // the plant comes out of the soil whole, as on the bench.
  r.pseudostem_corm = kind("pseudostem_corm", 8.15e9, 1.22e9);
  r.petiole_leaf = kind("petiole_leaf", 8.15e9, 1.22e9);
  // Assumption: no sister-mother value in the paper. Stiffness per area ~ E_corm / 10 mm (the corm's
  // Young's modulus over a typical filling-sphere spacing); strength the calibrated corm-soil X4.
  r.sister_mother = kind("sister_mother", 5.30e6 / 0.010, 1.18e5);
  r.mother.dims = Eigen::Vector3d(64.26e-3, 64.46e-3, 83.01e-3);  // paper 2.1.1, mean of 60 mother corms
  for (std::size_t k = 0; k < 3; ++k) r.petioles.push_back(default_petiole(k, 3));
  return r;
}

PlantRecipe parse_recipe(const fs::path& file) {
  const toml::table t = parse_toml(file);
  Context c{file.string(), file.parent_path(), {}};
  return parse_table(t, c);
}

std::string canonical_text(const PlantRecipe& r) {
  std::ostringstream o;
  o << "name=" << r.name << "\nseed=" << r.seed << "\nscale=" << exact(r.scale)
    << "\nexposed=" << exact(r.corm_exposed) << "\n";
  for (const auto& m : r.materials)
    o << "material " << m.name << ' ' << exact(m.density) << ' ' << exact(m.youngs_modulus) << ' '
      << exact(m.poisson_ratio) << '\n';
  for (const auto& x : r.interactions)
    o << "interaction " << x.material_a << ' ' << x.material_b << ' ' << exact(x.restitution) << ' '
      << exact(x.static_friction) << ' ' << exact(x.rolling_friction) << '\n';
  for (const BondKind* k : {&r.petiole_petiole, &r.pseudostem_corm, &r.petiole_leaf, &r.sister_mother})
    o << "bond " << k->name << ' ' << exact(k->normal_stiffness) << ' ' << exact(k->shear_stiffness) << ' '
      << exact(k->normal_strength) << ' ' << exact(k->shear_strength) << '\n';
  o << "moisture " << exact(r.moisture.corm) << ' ' << exact(r.moisture.petiole) << ' '
    << exact(r.moisture.soil) << ' ' << exact(r.moisture.water_density) << '\n';
  auto corm = [&](const char* what, const CormSource& s) {
    o << what << " scan=" << s.scan.string() << " model=" << s.model.string() << " dims=" << exact(s.dims.x())
      << ',' << exact(s.dims.y()) << ',' << exact(s.dims.z()) << " units=" << s.units
      << " spheres=" << s.spheres << " min_radius=" << exact(s.min_radius) << '\n';
  };
  corm("mother", r.mother);
  for (const auto& s : r.sisters) {
    corm(s.name.c_str(), s.source);
    o << "  azimuth=" << exact(s.azimuth) << " tilt=" << exact(s.tilt) << " offset=" << exact(s.height_offset)
      << '\n';
  }
  o << "pseudostem " << exact(r.pseudostem.diameter) << ' ' << exact(r.pseudostem.top_height) << ' '
    << exact(r.pseudostem.particle_radius) << '\n';
  for (const auto& p : r.petioles) {
    o << "petiole " << p.name << ' ' << exact(p.height) << ' ' << exact(p.tilt) << ' ' << exact(p.azimuth);
    for (double d : p.diameters) o << ' ' << exact(d);
    o << ' ' << exact(p.wall) << ' ' << exact(p.particle_radius) << " leaf " << exact(p.leaf.mass) << ' '
      << exact(p.leaf.height) << ' ' << p.leaf.particles << ' ' << exact(p.leaf.particle_radius) << '\n';
  }
  return o.str();
}

namespace {

/// One axis of a library's product: a dotted recipe key and the values it takes.
struct Axis {
  std::string key;
  std::vector<const toml::node*> values;
};

/// Axes of the product, in order: scans, then every array under [vary] (sorted by dotted key).
std::vector<Axis> library_axes(const toml::table& lib, Section& s) {
  std::vector<Axis> axes;
  if (const toml::node* sn = lib.get("scans")) {
    const toml::array* a = sn->as_array();
    if (!a || a->empty()) s.fail("scans", "'scans' must be a non-empty array of paths", "");
    Axis ax{"corm.scan", {}};
    for (const auto& e : *a) {
      if (!e.is_string()) s.fail("scans", "'scans' must hold strings", "");
      ax.values.push_back(&e);
    }
    axes.push_back(ax);
  }
  std::function<void(const toml::table&, const std::string&)> flatten = [&](const toml::table& t, const std::string& prefix) {
    for (const auto& [k, v] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (v.is_table()) {
        flatten(*v.as_table(), key);
      } else if (const toml::array* a = v.as_array(); a && !a->empty()) {
        Axis ax{key, {}};
        for (const auto& e : *a) ax.values.push_back(&e);
        axes.push_back(ax);
      } else {
        throw InputError(s.where_node(key, &v), "[vary] '" + key + "' must be a non-empty array of values",
                         "write " + key + " = [a, b, ...]");
      }
    }
  };
  if (const toml::node* v = lib.get("vary")) {
    if (!v->is_table()) s.fail("vary", "'vary' must be a table", "write [vary]");
    flatten(*v->as_table(), "");
  }
  // finish() for the top level: "scans" is handled above.
  for (const auto& [key, node] : lib) {
    const std::string k(key.str());
    if (k != "name" && k != "recipe" && k != "seed" && k != "threads" && k != "scans" && k != "vary")
      throw InputError(s.where_node(k, &node), "unknown key '" + k + "' in the library",
                       "known keys: name, recipe, seed, threads, scans, [vary]");
  }
  return axes;
}

/// Model `idx` (0-based) of the product: the base recipe parsed afresh with the picked value of every
/// axis put in, the last axis varying fastest.
LibraryEntry library_entry(const LibraryPlan& plan, const fs::path& base, const std::vector<Axis>& axes,
                           const Section& ls, std::size_t idx) {
  const fs::path& file = plan.file;
  toml::table t = parse_toml(base);
  Context c{base.string(), base.parent_path(), {}};
  LibraryEntry e;
  char id[16];
  std::snprintf(id, sizeof id, "m%04zu", idx + 1);
  e.id = id;
  std::size_t rest = idx;
  std::vector<std::size_t> pick(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {  // the last axis varies fastest
    pick[a] = rest % axes[a].values.size();
    rest /= axes[a].values.size();
  }
  bool seed_varied = false;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const toml::node& v = *axes[a].values[pick[a]];
    const std::string where = ls.where_node(axes[a].key, &v);
    if (axes[a].key == "corm.scan") {
      // A scan from the library: relative to the library file, and it replaces the base's corm source.
      fs::path p(*v.value<std::string>());
      if (p.is_relative()) p = fs::absolute(file.parent_path() / p).lexically_normal();
      if (toml::node* cn = t.get("corm"); cn && cn->is_table()) {
        cn->as_table()->erase("model");
        cn->as_table()->erase("dims_mm");
      }
      set_dotted(t, "corm.scan", toml::value<std::string>(p.string()));
    } else {
      set_dotted(t, axes[a].key, v);
    }
    seed_varied = seed_varied || axes[a].key == "seed";
    c.override_where[axes[a].key] = where;
    e.parameters[axes[a].key] = value_text(v);
  }
  // Deterministic per-model seed: the same library gives every model the same seed on every run and
  // in every process (serial, threads, MPI ranks).
  if (!seed_varied) {
    const std::uint64_t seed = splitmix64(plan.seed ^ (0x9E3779B97F4A7C15ull * (idx + 1))) >> 33;
    t.insert_or_assign("seed", static_cast<std::int64_t>(seed));
    c.override_where["seed"] = file.string();
  }
  e.recipe = parse_table(t, c);
  e.recipe.name = plan.name + "/" + e.id;
  return e;
}

}  // namespace

LibraryPlan parse_library(const fs::path& file) {
  const toml::table lib = parse_toml(file);
  Context lc{file.string(), file.parent_path(), {}};
  Section s = root_section(lib, lc);
  LibraryPlan plan;
  plan.file = file;
  plan.name = opt_str(s, "name").value_or(file.stem().string());
  const auto recipe = opt_str(s, "recipe");
  if (!recipe) s.fail("", "the library names no base recipe", "add recipe = \"taro-paper.toml\"");
  fs::path base = *recipe;
  if (base.is_relative()) base = (file.parent_path() / base).lexically_normal();
  std::string why;
  if (!exists_or_why(base, why))
    s.fail("recipe",
           "base recipe '" + *recipe + "' not found (looked for " + base.string() + ")" +
               (why.empty() ? "" : ": " + why),
           "check the path");
  plan.seed = seed(s, plan.seed);
  plan.threads = integer(s, "threads", 0);
  require(plan.threads >= 0, s, "threads", "'threads' must not be negative", "0 picks the hardware's count");
  const std::vector<Axis> axes = library_axes(lib, s);
  std::size_t total = 1;
  for (const auto& a : axes) total *= a.values.size();
  if (total > 100000) s.fail("vary", "the library expands to " + std::to_string(total) + " models", "vary fewer keys");
  for (std::size_t idx = 0; idx < total; ++idx)
    plan.entries.push_back(library_entry(plan, base, axes, s, idx));
  return plan;
}

}  // namespace plantdem::builder
