#pragma once
// A model variant: the plant as given, with candidate effects switched on and model parameters changed by
// name. The model file itself is never edited by a variant; apply_variant() makes the changed Model and
// BinConfig, and the effects act through hooks of run_pull.
//
// Rationale.
// - Effects come from the effects table (effects/effect_table.hpp), each with its parameters; a
//   parameter not named takes its table default. Model parameters are those of model_params().
// - A pull runs with the plant's effects and the variant's (merged_effects), one list with every effect
//   exactly once, so the key of a variant and the pull it runs cannot disagree.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pull/effect_hooks.hpp"
#include "pull/model_params.hpp"

namespace plantdem::pull {

/// The plant as given, with effects switched on and model parameters changed.
struct Variant {
  std::vector<EffectSetting> effects;
  /// Model parameter values by name (see model_params()); a name not given keeps the model's value.
  std::map<std::string, double> params;
  /// Seed of the soil bed's realisation (radii and lattice jitter, SoilSpec::seed); 0 keeps the
  /// configuration's own (1). Another seed is the same soil, grain for grain another bed: what a bench's
  /// trough is to the model's.
  std::uint64_t bed_seed = 0;
};

/// Validates the variant (known effect and parameter names, values in range; InputError naming `where`)
/// and applies its model parameters to copies of the plant and the bin configuration.
void apply_variant(const Variant& v, Model& plant, BinConfig& cfg, const std::string& where);

/// A stable text key of the variant (sorted names, values to 17 digits, ` bed_seed=K` when one is set):
/// part of the cache key.
std::string variant_key(const Variant& v);

/// One `--set` assignment added to the variant: "X3=7e6" or "soil_soil.static_friction=0.4" (a model
/// parameter, model_params()), or "EFFECT.PARAM=VALUE" for an effect the variant already switches on.
/// InputError naming `where` (the option) for a malformed assignment, an unknown name, an effect not
/// switched on, or a value out of range.
void add_assignment(Variant& v, const std::string& assignment, const std::string& where);

/// The effects a pull of `plant` under variant `v` runs with: the plant's own (Model::effects), then the
/// variant's; a variant effect of the same name as a plant effect replaces it (a recalibration).
std::vector<EffectSetting> merged_effects(const Model& plant, const Variant& v);

/// InputError naming `where` for an effect list with an unknown effect or parameter, an effect switched
/// on twice, or a parameter value out of its range.
void check_effect_list(const std::vector<EffectSetting>& list, const std::string& where);

}  // namespace plantdem::pull
