// Model variants and batches of pulls (pull/simulate.hpp).
//
// Rationale.
// - Model parameters. X1, X2 are the petiole_petiole bond kind of the plant (S_n = S_t = X1,
//   sigma_max = tau_max = X2: the paper sets them equal, 2.3.3); X3, X4 the soil-plant bond of the bin
//   (SoilContact); X5 is given as printed in the paper and turned into the engine's surface energy as
//   pull/taro_defaults.hpp reads it (gamma = X5 x 1e-6 / 2), times the bin's soil radius over the
//   paper's (the quick bin scales gamma with R, soil_bed.hpp), so one X5 means the same soil in both
//   configurations. Their ranges are the paper's single-factor levels (Table 4; its Table 3 ranges are
//   not in the text). The contact parameters are Table 2 pairs; a pair the model lacks is added with
//   the paper's values before it is changed.
// - Beds. A bed is settled for the plant with only the bed-shaping parameters of the variant applied
//   (ModelParam::shapes_bed: soil contacts), so a variant that changes bonds, cohesion or the plate
//   friction pulls on the bed of the plant as given (same bed key), and one that changes a soil contact
//   settles its own. Beds are prepared before the pool starts, each on all the batch's threads.
// - Effects. A pull runs with the plant's effects and the variant's (merged_effects); the plant copy
//   handed to run_pull has its own list cleared, so the spec carries every effect exactly once.
// - Cache. One JSON file per finished pull, named by its key. The key holds the engine build (SHA-256
//   of the running executable), not only the version string, so a rebuilt engine never reads pulls of
//   another build. A file that does not parse as a complete
//   entry of this key is simulated again (an interrupted write cannot leave one: files are written
//   atomically).
#include "pull/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "effects/effect_table.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/sha256.hpp"

namespace plantdem::pull {

namespace {

using nlohmann::json;

constexpr const char* kCacheFormat = "plantdem-pull-result";
constexpr int kCacheVersion = 1;

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string g6(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Friction and restitution ranges of the contact parameters. Table 2's pairs lie at static friction
// 0.25-0.76 and restitution 0.09-0.33; the ranges are the physical span of such pairs: static friction
// 0.1 (wet smooth steel on plant tissue) to 1.0 (a dense soil's internal friction angle of 45 deg),
// restitution 0.05 (moist soil, nearly plastic) to 0.9 (well above any of the table's biological pairs).
constexpr double kFrictionMin = 0.1, kFrictionMax = 1.0;
constexpr double kRestitutionMin = 0.05, kRestitutionMax = 0.9;

std::vector<ModelParam> make_params() {
  std::vector<ModelParam> p = {
      {"X1", "N/m^3", 1.0e9, 1.2e10,
       "petiole-petiole bond normal and tangential stiffness S_n = S_t (paper 3.1.2: 8.15e9; range: Table 4 levels)",
       false},
      {"X2", "Pa", 5.0e8, 1.5e9,
       "petiole-petiole bond normal and tangential critical stress (paper 3.1.2: 1.22e9; range: Table 4 levels)",
       false},
      {"X3", "N/m^3", 5.0e5, 1.0e7,
       "corm-soil (and petiole-soil) bond normal and tangential stiffness (paper 3.1.2: 6.65e6; range: Table 4)",
       false},
      {"X4", "Pa", 1.0e4, 1.6e5,
       "corm-soil (and petiole-soil) bond normal and tangential critical stress (paper 3.1.2: 1.18e5; range: Table 4)",
       false},
      {"X5", "J/m^3 (as printed)", 1.0e5, 1.0e7,
       "soil-soil surface energy as the paper prints it (3.1.2: 4.15e6); the engine's gamma = X5 x 1e-6 / 2 J/m^2, "
       "scaled with the soil radius in the quick bin (pull/taro_defaults.hpp); range: Table 4",
       false},
  };
  struct Pair {
    const char* a;
    const char* b;
    bool bed;
    const char* what;
  };
  // The pairs that carry the pull: plate grip, corm and petiole in the soil, the soil itself.
  const Pair pairs[] = {{"petiole", "steel", false, "clamping plate on the petiole: the grip (paper Table 2: 0.6135)"},
                        {"corm", "soil", true, "corm against the soil it is pulled through (Table 2: 0.4457)"},
                        {"petiole", "soil", true, "petiole against the soil (Table 2: 0.7054)"},
                        {"soil", "soil", true, "soil against soil: the bed's shear strength (Table 2: 0.3853)"}};
  for (const Pair& q : pairs)
    p.push_back({std::string(q.a) + "_" + q.b + ".static_friction", "-", kFrictionMin, kFrictionMax,
                 std::string("static friction coefficient, ") + q.what, q.bed});
  p.push_back({"soil_soil.restitution", "-", kRestitutionMin, kRestitutionMax,
               "soil-soil coefficient of restitution (Table 2: 0.1230)", true});
  return p;
}

/// Soil radius of the bin over the paper's: the factor the quick bin scales the surface energy by.
double x5_scale(const BinConfig& cfg) {
  const SoilSpec paper = paper_bin().soil;
  return (cfg.soil.radius_min + cfg.soil.radius_max) / (paper.radius_min + paper.radius_max);
}

/// "a_b.field" -> materials a, b and the field; false for X1-X5.
bool split_contact(const std::string& name, std::string& a, std::string& b, std::string& field) {
  const auto dot = name.find('.');
  if (dot == std::string::npos) return false;
  const std::string pair = name.substr(0, dot);
  field = name.substr(dot + 1);
  const auto us = pair.find('_');
  if (us == std::string::npos) return false;
  a = pair.substr(0, us);
  b = pair.substr(us + 1);
  return true;
}

const Interaction* find_pair(const std::vector<Interaction>& v, const std::string& a, const std::string& b) {
  for (const Interaction& x : v)
    if ((x.material_a == a && x.material_b == b) || (x.material_a == b && x.material_b == a)) return &x;
  return nullptr;
}

/// The interaction of (a, b) in the plant, added from the paper's Table 2 when the model lacks it.
Interaction& pair_of(Model& plant, const std::string& a, const std::string& b, const std::string& where) {
  for (Interaction& x : plant.plant.interactions)
    if ((x.material_a == a && x.material_b == b) || (x.material_a == b && x.material_b == a)) return x;
  const std::vector<Interaction> paper = paper_interactions();
  const Interaction* x = find_pair(paper, a, b);
  if (!x) throw InputError(where, "no contact parameters for '" + a + "'-'" + b + "'", "add the pair to the model");
  plant.plant.interactions.push_back(*x);
  return plant.plant.interactions.back();
}

BondKind& petiole_kind(Model& plant, const std::string& name, const std::string& where) {
  for (BondKind& k : plant.plant.bond_kinds)
    if (k.name == "petiole_petiole") return k;
  throw InputError(where, "the model has no petiole_petiole bond kind, which " + name + " sets",
                   "build the plant with `plantdem build` (its petioles carry that kind)");
}

void check_value(const ModelParam& p, double v, const std::string& where) {
  if (std::isfinite(v) && v >= p.min && v <= p.max) return;
  throw InputError(where, p.name + " = " + g6(v) + " " + p.unit + " is outside its range",
                   "give a value in [" + g6(p.min) + ", " + g6(p.max) + "] " + p.unit);
}

void check_effects(const std::vector<EffectSetting>& list, const std::string& where) {
  std::set<std::string> seen;
  for (const EffectSetting& e : list) {
    const effects::EffectEntry& entry = effects::find_effect(e.name, where);
    if (!seen.insert(e.name).second)
      throw InputError(where, "effect '" + e.name + "' is switched on twice", "name each effect once");
    for (const auto& [k, v] : e.params) {
      const effects::EffectParam& p = effects::find_param(entry, k, where);
      effects::check_param_value(entry, p, v, where);
    }
  }
}

/// Sets parameter `name` to `v` in the plant and bin copies (already validated).
void set_param(const std::string& name, double v, Model& plant, BinConfig& cfg, const std::string& where) {
  if (name == "X1") {
    BondKind& k = petiole_kind(plant, name, where);
    k.normal_stiffness = k.shear_stiffness = v;
  } else if (name == "X2") {
    BondKind& k = petiole_kind(plant, name, where);
    k.normal_strength = k.shear_strength = v;
  } else if (name == "X3") {
    cfg.soil.contact.bond_stiffness = v;
  } else if (name == "X4") {
    cfg.soil.contact.bond_strength = v;
  } else if (name == "X5") {
    cfg.soil.contact.surface_energy = v * 1e-6 / 2.0 * x5_scale(cfg);
  } else {
    std::string a, b, field;
    split_contact(name, a, b, field);
    Interaction& x = pair_of(plant, a, b, where);
    if (field == "static_friction") x.static_friction = v;
    else x.restitution = v;
  }
}

// ---- content text of the cache key --------------------------------------------------------------------

void plant_text(std::ostream& o, const Model& m) {
  for (const Material& x : m.materials)
    o << "material " << x.name << ' ' << g17(x.density) << ' ' << g17(x.youngs_modulus) << ' ' << g17(x.poisson_ratio)
      << '\n';
  for (const ClumpTemplate& t : m.templates) {
    o << "template " << t.name << ' ' << t.material << ' ' << g17(t.volume) << ' ' << g17(t.mass) << ' '
      << g17(t.sphere_density) << ' ' << g17(t.sphere_volume_sum);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) o << ' ' << g17(t.inertia(i, j));
    for (const TemplateSphere& s : t.spheres)
      o << ' ' << g17(s.center.x()) << ' ' << g17(s.center.y()) << ' ' << g17(s.center.z()) << ' ' << g17(s.radius);
    o << '\n';
  }
  const PlantData& p = m.plant;
  for (const Interaction& x : p.interactions)
    o << "interaction " << x.material_a << ' ' << x.material_b << ' ' << g17(x.restitution) << ' '
      << g17(x.static_friction) << ' ' << g17(x.rolling_friction) << '\n';
  for (const Organ& x : p.organs)
    o << "organ " << x.name << ' ' << x.material << ' ' << g17(x.volume) << ' ' << g17(x.mass) << ' '
      << g17(x.particle_mass) << ' ' << g17(x.particle_density) << ' ' << g17(x.moisture) << '\n';
  for (const PlantParticle& q : p.particles)
    o << "p " << g17(q.position.x()) << ' ' << g17(q.position.y()) << ' ' << g17(q.position.z()) << ' ' << g17(q.radius)
      << ' ' << g17(q.contact_radius) << ' ' << g17(q.density) << ' ' << q.material << ' ' << q.organ << ' ' << q.clump
      << ' ' << q.clump_sphere << '\n';
  for (const ClumpInstance& c : p.clumps)
    o << "clump " << c.template_name << ' ' << c.organ << ' ' << g17(c.position.x()) << ' ' << g17(c.position.y()) << ' '
      << g17(c.position.z()) << ' ' << g17(c.orientation.w()) << ' ' << g17(c.orientation.x()) << ' '
      << g17(c.orientation.y()) << ' ' << g17(c.orientation.z()) << '\n';
  for (const BondKind& k : p.bond_kinds)
    o << "kind " << k.name << ' ' << g17(k.normal_stiffness) << ' ' << g17(k.shear_stiffness) << ' '
      << g17(k.normal_strength) << ' ' << g17(k.shear_strength) << '\n';
  for (const Bond& b : p.bonds) o << "b " << b.i << ' ' << b.j << ' ' << g17(b.radius) << ' ' << b.kind << '\n';
}

void effects_text(std::ostream& o, const std::vector<EffectSetting>& list) {
  for (const EffectSetting& e : list) {
    o << "effect " << e.name;
    for (const auto& [k, v] : e.params) o << ' ' << k << '=' << g17(v);
    o << '\n';
  }
}

/// Every field of the spec that shapes the sensor series (not the run folder, threads, snapshots,
/// checkpoints or the resume test switches).
void spec_text(std::ostream& o, const PullSpec& s) {
  o << "spec " << g17(s.speed) << ' ' << clamp_mode_name(s.mode) << ' ' << g17(s.clamp_force) << ' '
    << g17(s.clamp_speed) << " plates " << g17(s.plates.width) << ' ' << g17(s.plates.height) << ' '
    << g17(s.plates.thickness) << ' ' << g17(s.plates.bottom) << ' ' << g17(s.plates.gap) << ' ' << g17(s.touch_force)
    << ' ' << g17(s.eta_tolerance) << ' ' << g17(s.eta_window) << ' ' << g17(s.servo_gain) << ' ' << g17(s.clearance)
    << ' ' << g17(s.hang_time) << ' ' << g17(s.max_time) << ' ' << g17(s.sample_interval) << '\n';
  effects_text(o, s.effects);
}

void cfg_text(std::ostream& o, const BinConfig& c) {
  const SoilSpec& s = c.soil;
  const SettleSpec& st = c.settle;
  o << "bin " << c.name << " trough " << g17(c.trough.length) << ' ' << g17(c.trough.width) << ' '
    << g17(c.trough.height) << " soil " << s.count << ' ' << g17(s.fill_depth) << ' ' << g17(s.radius_min) << ' '
    << g17(s.radius_max) << ' ' << g17(s.moisture) << ' ' << g17(s.contact.surface_energy) << ' '
    << g17(s.contact.bond_stiffness) << ' ' << g17(s.contact.bond_strength) << ' ' << s.seed << " settle "
    << g17(st.damping) << ' ' << g17(st.kinetic_ratio) << ' ' << g17(st.min_time) << ' ' << g17(st.max_time) << ' '
    << g17(st.check_interval) << ' ' << g17(st.packing) << ' ' << g17(st.surface_tolerance) << ' '
    << g17(st.shift_speed) << ' ' << st.max_shifts << ' ' << st.rolling_friction << ' ' << g17(c.rayleigh_fraction)
    << ' ' << g17(c.bond_step_fraction) << '\n';
}

/// One job as simulate() runs it: the changed plant (effects cleared), bin, the plant for the bed,
/// and the spec with the merged effects.
struct Prepared {
  Model plant, bed_plant;
  BinConfig cfg;
  PullSpec spec;
  std::string key, bed;
};

Prepared prepare(const Model& plant, const std::string& where, const SimJob& job, const SimOptions& opt) {
  Prepared p;
  p.plant = plant;
  p.cfg = opt.quick ? quick_bin() : paper_bin();
  apply_variant(job.variant, p.plant, p.cfg, where);
  // The bed: the plant as given with only the soil contacts of the variant.
  p.bed_plant = plant;
  BinConfig unused = p.cfg;  // bed-shaping parameters are contact pairs of the plant: the bin is untouched
  for (const auto& [name, v] : job.variant.params)
    if (find_model_param(name, where).shapes_bed) set_param(name, v, p.bed_plant, unused, where);
  p.bed_plant.effects.clear();
  p.spec = job.spec;
  if (opt.quick) apply_quick(p.spec);
  p.spec.run_dir.clear();
  p.spec.snapshot_interval = 0.0;
  p.spec.checkpoint_interval = 0.0;
  p.spec.resume = false;
  p.spec.interrupt_at = 0.0;
  p.spec.effects = merged_effects(plant, job.variant);
  p.plant.effects.clear();
  check_effects(plant.effects, where);
  validate_pull(p.plant, p.cfg, p.spec, where);
  p.bed = bed_key(p.bed_plant, p.cfg);
  return p;
}

/// The engine build: SHA-256 of the running executable. The version string alone does not change when
/// the engine's code does, and a pull cached by another build may differ from what this one computes.
const std::string& engine_build() {
  static const std::string id = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("unknown-build") : io::sha256_file(exe);
  }();
  return id;
}

std::string key_of(const Model& plant, const Prepared& p, const Variant& v) {
  std::ostringstream o;
  o << kCacheFormat << ' ' << kCacheVersion << ' ' << kVersion << ' ' << engine_build() << '\n';
  plant_text(o, plant);
  effects_text(o, plant.effects);
  o << "variant " << variant_key(v) << '\n';
  spec_text(o, p.spec);
  cfg_text(o, p.cfg);
  o << "bed " << p.bed << '\n';
  return io::sha256_text(o.str());
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double get(const json& j, const char* k) {
  const json& x = j.at(k);
  return x.is_null() ? std::nan("") : x.get<double>();
}

}  // namespace

const std::vector<ModelParam>& model_params() {
  static const std::vector<ModelParam> params = make_params();
  return params;
}

const ModelParam& find_model_param(const std::string& name, const std::string& where) {
  for (const ModelParam& p : model_params())
    if (p.name == name) return p;
  std::string known;
  for (const ModelParam& p : model_params()) known += (known.empty() ? "" : ", ") + p.name;
  throw InputError(where, "unknown model parameter '" + name + "'", "use one of: " + known);
}

double model_param_value(const Model& plant, const BinConfig& cfg, const std::string& name) {
  find_model_param(name, "model parameter");
  if (name == "X1" || name == "X2") {
    for (const BondKind& k : plant.plant.bond_kinds)
      if (k.name == "petiole_petiole") return name == "X1" ? k.normal_stiffness : k.normal_strength;
    throw InputError("model parameter " + name, "the model has no petiole_petiole bond kind",
                     "build the plant with `plantdem build`");
  }
  if (name == "X3") return cfg.soil.contact.bond_stiffness;
  if (name == "X4") return cfg.soil.contact.bond_strength;
  if (name == "X5") return cfg.soil.contact.surface_energy / (1e-6 / 2.0 * x5_scale(cfg));
  std::string a, b, field;
  split_contact(name, a, b, field);
  const Interaction* x = find_pair(plant.plant.interactions, a, b);
  const std::vector<Interaction> paper = paper_interactions();
  if (!x) x = find_pair(paper, a, b);
  if (!x) throw InputError("model parameter " + name, "no contact parameters for this pair", "add it to the model");
  return field == "static_friction" ? x->static_friction : x->restitution;
}

void apply_variant(const Variant& v, Model& plant, BinConfig& cfg, const std::string& where) {
  check_effects(v.effects, where);
  for (const auto& [name, value] : v.params) check_value(find_model_param(name, where), value, where);
  for (const auto& [name, value] : v.params) set_param(name, value, plant, cfg, where);
}

std::string variant_key(const Variant& v) {
  std::vector<const EffectSetting*> sorted;
  for (const EffectSetting& e : v.effects) sorted.push_back(&e);
  std::sort(sorted.begin(), sorted.end(), [](const auto* a, const auto* b) { return a->name < b->name; });
  std::string k = "effects[";
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    k += (i ? ";" : "") + sorted[i]->name + "{";
    bool first = true;
    for (const auto& [p, x] : sorted[i]->params) {
      k += (first ? "" : ",") + p + "=" + g17(x);
      first = false;
    }
    k += "}";
  }
  k += "] params[";
  bool first = true;
  for (const auto& [p, x] : v.params) {
    k += (first ? "" : ",") + p + "=" + g17(x);
    first = false;
  }
  return k + "]";
}

void add_assignment(Variant& v, const std::string& text, const std::string& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(where, "'" + text + "' is not NAME=VALUE",
                     "write a model parameter as X3=7e6 or soil_soil.static_friction=0.4, an effect parameter as "
                     "EFFECT.PARAM=VALUE");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  double x = 0.0;
  try {
    std::size_t used = 0;
    x = std::stod(value, &used);
    if (used != value.size()) throw std::invalid_argument(value);
  } catch (const std::exception&) {
    throw InputError(where, "'" + value + "' in '" + text + "' is not a number", "give the value in SI, e.g. 7e6");
  }
  for (const ModelParam& p : model_params())
    if (p.name == name) {
      check_value(p, x, where);
      v.params[name] = x;
      return;
    }
  const auto dot = name.find('.');
  if (dot == std::string::npos) find_model_param(name, where);  // throws, listing the names
  const std::string effect = name.substr(0, dot), param = name.substr(dot + 1);
  const effects::EffectEntry& entry = effects::find_effect(effect, where);
  const effects::EffectParam& p = effects::find_param(entry, param, where);
  effects::check_param_value(entry, p, x, where);
  for (EffectSetting& e : v.effects)
    if (e.name == effect) {
      e.params[param] = x;
      return;
    }
  throw InputError(where, "effect '" + effect + "' is not switched on", "add --effect " + effect);
}

std::vector<EffectSetting> merged_effects(const Model& plant, const Variant& v) {
  return pull_effects(plant, v.effects);  // run_pull's own rule, so the two cannot disagree
}

std::filesystem::path default_pull_cache() { return default_bed_cache() / "pulls"; }

std::string job_key(const Model& plant, const SimJob& job, const SimOptions& opt) {
  const Prepared p = prepare(plant, "model", job, opt);
  return key_of(plant, p, job.variant);
}

std::string result_cache_text(const PullResult& r, const std::string& key) {
  json j;
  j["format"] = kCacheFormat;
  j["format_version"] = kCacheVersion;
  j["plantdem_version"] = kVersion;
  j["key"] = key;
  j["config"] = r.config;
  j["pull_speed_m_s"] = r.spec.speed;
  for (const auto& [name, v] :
       std::initializer_list<std::pair<const char*, double>>{{"t_touch", r.t_touch},
                                                            {"t_pull_start", r.t_pull_start},
                                                            {"t_slip_stop", r.t_slip_stop},
                                                            {"f_c_slip_stop", r.f_c_slip_stop},
                                                            {"f_l_peak", r.f_l_peak},
                                                            {"t_peak", r.t_peak},
                                                            {"t_detach", r.t_detach},
                                                            {"f_l_hang", r.f_l_hang},
                                                            {"plant_mass", r.plant_mass},
                                                            {"carried_soil_mass", r.carried_soil_mass},
                                                            {"hanging_weight", r.hanging_weight},
                                                            {"mass_start", r.mass_start},
                                                            {"mass_end", r.mass_end},
                                                            {"energy_kinetic_end", r.energy_kinetic_end},
                                                            {"energy_elastic_end", r.energy_elastic_end},
                                                            {"dt", r.dt},
                                                            {"rayleigh", r.rayleigh},
                                                            {"wall_seconds", r.wall_seconds},
                                                            {"surface", r.surface}})
    j[name] = num(v);
  j["detached"] = r.detached;
  j["ledger_consistent"] = r.ledger_consistent;
  j["carried_soil"] = r.carried_soil;
  j["soil_particles"] = r.soil_particles;
  j["plant_particles"] = r.plant_particles;
  j["particles_start"] = r.particles_start;
  j["particles_end"] = r.particles_end;
  j["particles_outside"] = r.particles_outside;
  j["steps"] = r.steps;
  j["notes"] = r.notes;
  json bonds = json::array();
  for (const BondTally& b : r.bonds) bonds.push_back({{"kind", b.kind}, {"formed", b.formed}, {"broken", b.broken}});
  j["bonds"] = bonds;
  // Samples as columns: compact, and each column reads back into one vector.
  json cols;
  auto column = [&](const char* name, auto field) {
    json c = json::array();
    for (const Sample& s : r.samples) c.push_back(num(static_cast<double>(field(s))));
    cols[name] = std::move(c);
  };
  column("t", [](const Sample& s) { return s.t; });
  column("f_l1", [](const Sample& s) { return s.f_l1; });
  column("f_l2", [](const Sample& s) { return s.f_l2; });
  column("f_c", [](const Sample& s) { return s.f_c; });
  column("eta", [](const Sample& s) { return s.eta; });
  column("v_plate", [](const Sample& s) { return s.v_plate; });
  column("v_plant", [](const Sample& s) { return s.v_plant; });
  column("rise", [](const Sample& s) { return s.rise; });
  column("gap", [](const Sample& s) { return s.gap; });
  column("corm_bottom", [](const Sample& s) { return s.corm_bottom; });
  column("soil_bonds", [](const Sample& s) { return s.soil_bonds; });
  column("anchoring_bonds", [](const Sample& s) { return s.anchoring_bonds; });
  j["samples"] = cols;
  j["complete"] = true;
  return j.dump() + "\n";
}

std::optional<PullResult> parse_result_cache(const std::string& text, const std::string& key, const PullSpec& spec) {
  try {
    const json j = json::parse(text);
    if (j.at("format") != kCacheFormat || j.at("format_version") != kCacheVersion || j.at("key") != key ||
        j.at("complete") != true)
      return std::nullopt;
    PullResult r;
    r.spec = spec;
    r.config = j.at("config").get<std::string>();
    r.t_touch = get(j, "t_touch");
    r.t_pull_start = get(j, "t_pull_start");
    r.t_slip_stop = get(j, "t_slip_stop");
    r.f_c_slip_stop = get(j, "f_c_slip_stop");
    r.f_l_peak = get(j, "f_l_peak");
    r.t_peak = get(j, "t_peak");
    r.t_detach = get(j, "t_detach");
    r.f_l_hang = get(j, "f_l_hang");
    r.plant_mass = get(j, "plant_mass");
    r.carried_soil_mass = get(j, "carried_soil_mass");
    r.hanging_weight = get(j, "hanging_weight");
    r.mass_start = get(j, "mass_start");
    r.mass_end = get(j, "mass_end");
    r.energy_kinetic_end = get(j, "energy_kinetic_end");
    r.energy_elastic_end = get(j, "energy_elastic_end");
    r.dt = get(j, "dt");
    r.rayleigh = get(j, "rayleigh");
    r.wall_seconds = get(j, "wall_seconds");
    r.surface = get(j, "surface");
    r.detached = j.at("detached").get<bool>();
    r.ledger_consistent = j.at("ledger_consistent").get<bool>();
    r.carried_soil = j.at("carried_soil").get<int>();
    r.soil_particles = j.at("soil_particles").get<int>();
    r.plant_particles = j.at("plant_particles").get<int>();
    r.particles_start = j.at("particles_start").get<int>();
    r.particles_end = j.at("particles_end").get<int>();
    r.particles_outside = j.at("particles_outside").get<int>();
    r.steps = j.at("steps").get<long>();
    r.notes = j.at("notes").get<std::vector<std::string>>();
    for (const json& b : j.at("bonds"))
      r.bonds.push_back({b.at("kind").get<std::string>(), b.at("formed").get<int>(), b.at("broken").get<int>()});
    const json& c = j.at("samples");
    const std::size_t n = c.at("t").size();
    auto col = [&](const char* name) {
      const json& v = c.at(name);
      if (v.size() != n) throw std::runtime_error("column length");
      std::vector<double> out;
      out.reserve(n);
      for (const json& x : v) out.push_back(x.is_null() ? std::nan("") : x.get<double>());
      return out;
    };
    const auto t = col("t"), l1 = col("f_l1"), l2 = col("f_l2"), fc = col("f_c"), eta = col("eta"),
               vp = col("v_plate"), vq = col("v_plant"), rise = col("rise"), gap = col("gap"), cb = col("corm_bottom"),
               sb = col("soil_bonds"), ab = col("anchoring_bonds");
    r.samples.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      Sample& s = r.samples[i];
      s.t = t[i];
      s.f_l1 = l1[i];
      s.f_l2 = l2[i];
      s.f_c = fc[i];
      s.eta = eta[i];
      s.v_plate = vp[i];
      s.v_plant = vq[i];
      s.rise = rise[i];
      s.gap = gap[i];
      s.corm_bottom = cb[i];
      s.soil_bonds = static_cast<int>(sb[i]);
      s.anchoring_bonds = static_cast<int>(ab[i]);
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::vector<PullResult> simulate(const Model& plant, const std::string& plant_where, const std::vector<SimJob>& jobs,
                                 const SimOptions& opt) {
  using clock = std::chrono::steady_clock;
  std::mutex say_mutex;  // progress lines come from every worker
  auto say = [&](const std::string& line) {
    if (!opt.progress) return;
    std::lock_guard<std::mutex> lock(say_mutex);
    opt.progress(line);
  };
  // Everything is checked, and every key known, before anything runs.
  std::vector<Prepared> prep;
  prep.reserve(jobs.size());
  for (const SimJob& job : jobs) {
    prep.push_back(prepare(plant, plant_where, job, opt));
    prep.back().key = key_of(plant, prep.back(), job.variant);
  }
  const std::size_t n = jobs.size();
  std::vector<PullResult> results(n);
  std::vector<bool> done(n, false);
  if (!opt.cache_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.cache_dir, ec);
    if (ec)
      throw InputError(opt.cache_dir.string(), "cannot create the pull cache folder: " + ec.message(),
                       "give a writable folder");
    for (std::size_t k = 0; k < n; ++k) {
      const std::filesystem::path f = opt.cache_dir / (prep[k].key + ".json");
      std::ifstream in(f);
      if (!in) continue;
      std::stringstream ss;
      ss << in.rdbuf();
      if (auto r = parse_result_cache(ss.str(), prep[k].key, jobs[k].spec)) {
        results[k] = std::move(*r);
        done[k] = true;
      } else {
        say("simulate: " + f.string() + " is not a complete cache entry; simulating that pull again");
      }
    }
  }
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < n; ++k)
    if (!done[k]) todo.push_back(k);
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = opt.threads > 0 ? opt.threads : hw;
  const int workers = std::max(1, std::min(static_cast<int>(todo.size()), threads));
  const int per_run = std::max(1, threads / workers);
  say("simulate: " + std::to_string(n) + " pull(s), " + std::to_string(n - todo.size()) + " from the cache, " +
      std::to_string(todo.size()) + " to run (" + std::to_string(workers) + " at a time, " + std::to_string(per_run) +
      " thread(s) each)");
  if (todo.empty()) return results;

  // Beds: each distinct one prepared once, before the pool, on every thread of the batch.
  const std::filesystem::path bed_dir = opt.bed_cache.empty() ? default_bed_cache() : opt.bed_cache;
  std::map<std::string, SettledBed> beds;
  for (std::size_t k : todo) {
    const Prepared& p = prep[k];
    if (beds.count(p.bed)) continue;
    // The bin's X3-X5 do not shape a bed (bed_key leaves them out), so the job's own bin serves.
    beds.emplace(p.bed, prepare_bed(p.bed_plant, p.cfg, bed_dir, plant_where, say, threads));
  }

  std::mutex mutex;
  std::size_t next = 0, finished = 0;
  std::vector<std::exception_ptr> errors(n);
  const auto t0 = clock::now();
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&]() {
      while (true) {
        std::size_t k;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (next >= todo.size()) return;
          k = todo[next++];
        }
        const std::string tag = "simulate [" + std::to_string(k + 1) + "/" + std::to_string(n) + "] " +
                                g6(jobs[k].spec.speed) + " m/s";
        try {
          Prepared& p = prep[k];
          PullSpec s = p.spec;
          s.threads = per_run;
          const Progress inner = [&](const std::string& line) { say(tag + ": " + line); };
          PullResult r = run_pull(p.plant, beds.at(p.bed), p.cfg, s, plant_where, inner);
          r.spec = jobs[k].spec;
          if (!opt.cache_dir.empty())
            write_text_atomically(opt.cache_dir / (p.key + ".json"), result_cache_text(r, p.key));
          std::lock_guard<std::mutex> lock(mutex);
          results[k] = std::move(r);
          ++finished;
          const double wall = std::chrono::duration<double>(clock::now() - t0).count();
          const double left = wall / static_cast<double>(finished) * static_cast<double>(todo.size() - finished);
          char buf[160];
          std::snprintf(buf, sizeof buf, ": done in %.1f s (%zu of %zu run, about %.0f s left)",
                        results[k].wall_seconds, finished, todo.size(), left);
          say(tag + buf);
        } catch (...) {
          errors[k] = std::current_exception();
        }
      }
    });
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

analysis::Recording to_recording(const PullResult& r, const std::string& source) {
  analysis::Recording rec;
  rec.source = source;
  rec.condition.pull_speed = r.spec.speed;
  rec.condition.clamp_mode =
      r.spec.mode == ClampMode::fixed_force ? analysis::ClampMode::fixed_force : analysis::ClampMode::until_no_slip;
  if (r.spec.mode == ClampMode::fixed_force) rec.condition.clamp_force = r.spec.clamp_force;
  rec.header["pull_speed_m_s"] = g17(r.spec.speed);
  rec.header["clamp_mode"] = clamp_mode_name(r.spec.mode);
  if (r.spec.mode == ClampMode::fixed_force) rec.header["clamp_force_N"] = g17(r.spec.clamp_force);
  rec.header["simulated"] = "true";
  rec.header["quick"] = r.config == "quick" ? "true" : "false";
  const std::size_t n = r.samples.size();
  std::vector<double> l1(n), l2(n), l(n), c(n), eta(n);
  rec.t.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sample& s = r.samples[i];
    rec.t[i] = s.t;
    l1[i] = s.f_l1;
    l2[i] = s.f_l2;
    l[i] = s.f_l1 + s.f_l2;
    c[i] = s.f_c;
    eta[i] = s.eta;
  }
  rec.channels["F_L1"] = std::move(l1);
  rec.channels["F_L2"] = std::move(l2);
  rec.channels["F_L"] = std::move(l);
  rec.channels["F_C"] = std::move(c);
  rec.channels["eta"] = std::move(eta);
  rec.units = {{"time", "s"}, {"F_L1", "N"}, {"F_L2", "N"}, {"F_L", "N"}, {"F_C", "N"}, {"eta", ""}};
  return rec;
}

}  // namespace plantdem::pull
