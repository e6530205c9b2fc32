// Model variants (pull/variant.hpp): validating, applying and keying them, and `--set` assignments.
#include "pull/variant.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "effects/effect_table.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

void check_effect_list(const std::vector<EffectSetting>& list, const std::string& where) {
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

void apply_variant(const Variant& v, Model& plant, BinConfig& cfg, const std::string& where) {
  check_effect_list(v.effects, where);
  for (const auto& [name, value] : v.params) check_model_param(find_model_param(name, where), value, where);
  for (const auto& [name, value] : v.params) set_model_param(name, value, plant, cfg, where);
  if (v.bed_seed != 0) cfg.soil.seed = v.bed_seed;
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
      k += (first ? "" : ",") + p + "=" + support::exact(x);
      first = false;
    }
    k += "}";
  }
  k += "] params[";
  bool first = true;
  for (const auto& [p, x] : v.params) {
    k += (first ? "" : ",") + p + "=" + support::exact(x);
    first = false;
  }
  k += "]";
  if (v.bed_seed != 0) k += " bed_seed=" + std::to_string(v.bed_seed);
  return k;
}

void add_assignment(Variant& v, const std::string& text, const std::string& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(
        where, "'" + text + "' is not NAME=VALUE",
        "write a model parameter as X3=7e6 or soil_soil.static_friction=0.4, an effect parameter as "
        "EFFECT.PARAM=VALUE");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  double x = 0.0;
  try {
    std::size_t used = 0;
    x = std::stod(value, &used);
    if (used != value.size()) throw std::invalid_argument(value);
  } catch (const std::exception&) {
    throw InputError(where, "'" + value + "' in '" + text + "' is not a number",
                     "give the value in SI, e.g. 7e6");
  }
  for (const ModelParam& p : model_params())
    if (p.name == name) {
      check_model_param(p, x, where);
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

}  // namespace plantdem::pull
