// The model-parameter catalogue (pull/model_params.hpp): names, ranges, reading and setting.
#include "pull/model_params.hpp"

#include <cmath>

#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

using support::format_number;

// Friction and restitution ranges of the contact parameters. Table 2's pairs lie at static friction
// 0.25-0.76 and restitution 0.09-0.33; the ranges are the physical span of such pairs: static friction
// 0.1 (wet smooth steel on plant tissue) to 1.0 (a dense soil's internal friction angle of 45 deg),
// restitution 0.05 (moist soil, nearly plastic) to 0.9 (well above any of the table's biological pairs).
constexpr double kFrictionMin = 0.1, kFrictionMax = 1.0;
constexpr double kRestitutionMin = 0.05, kRestitutionMax = 0.9;

std::vector<ModelParam> make_params() {
  std::vector<ModelParam> p = {
      {"X1", "N/m^3", 1.0e9, 1.2e10,
       "petiole-petiole bond normal and tangential stiffness S_n = S_t (paper 3.1.2: 8.15e9; range: Table 4 "
       "levels)",
       false},
      {"X2", "Pa", 5.0e8, 1.5e9,
       "petiole-petiole bond normal and tangential critical stress (paper 3.1.2: 1.22e9; range: Table 4 "
       "levels)",
       false},
      {"X3", "N/m^3", 5.0e5, 1.0e7,
       "corm-soil (and petiole-soil) bond normal and tangential stiffness (paper 3.1.2: 6.65e6; range: Table "
       "4)",
       false},
      {"X4", "Pa", 1.0e4, 1.6e5,
       "corm-soil (and petiole-soil) bond normal and tangential critical stress (paper 3.1.2: 1.18e5; range: "
       "Table 4)",
       false},
      {"X5", "J/m^3 (as printed)", 1.0e5, 1.0e7,
       "soil-soil surface energy as the paper prints it (3.1.2: 4.15e6); the engine's gamma = X5 x 1e-6 / 2 "
       "J/m^2, "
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
  const Pair pairs[] = {
      {"petiole", "steel", false, "clamping plate on the petiole: the grip (paper Table 2: 0.6135)"},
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
  if (!x)
    throw InputError(where, "no contact parameters for '" + a + "'-'" + b + "'", "add the pair to the model");
  plant.plant.interactions.push_back(*x);
  return plant.plant.interactions.back();
}

BondKind& petiole_kind(Model& plant, const std::string& name, const std::string& where) {
  for (BondKind& k : plant.plant.bond_kinds)
    if (k.name == "petiole_petiole") return k;
  throw InputError(where, "the model has no petiole_petiole bond kind, which " + name + " sets",
                   "build the plant with `plantdem build` (its petioles carry that kind)");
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
  if (!x)
    throw InputError("model parameter " + name, "no contact parameters for this pair", "add it to the model");
  return field == "static_friction" ? x->static_friction : x->restitution;
}

void check_model_param(const ModelParam& p, double v, const std::string& where) {
  if (std::isfinite(v) && v >= p.min && v <= p.max) return;
  throw InputError(
      where, p.name + " = " + format_number("%g", v) + " " + p.unit + " is outside its range",
      "give a value in [" + format_number("%g", p.min) + ", " + format_number("%g", p.max) + "] " + p.unit);
}

void set_model_param(const std::string& name, double v, Model& plant, BinConfig& cfg,
                     const std::string& where) {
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
    if (field == "static_friction")
      x.static_friction = v;
    else
      x.restitution = v;
  }
}

}  // namespace plantdem::pull
