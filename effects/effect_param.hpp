#pragma once
// What the effects library says about itself: one EffectEntry per candidate physical effect, each with
// the source of its formula and its parameters (SI unit, default, physical range). Each effect's file
// defines its entry; effects/effect_table.hpp lists them once. Kept apart from the table so an effect's
// file can define its entry without including every other effect.
#include <span>
#include <string_view>

namespace plantdem::effects {

/// One physical parameter of an effect. Values are SI (unit spelled out); min <= default <= max.
struct EffectParam {
  std::string_view name;         ///< key used by scripts and `--set EFFECT.PARAM=VALUE`
  std::string_view unit;         ///< SI unit ("Pa", "m", "N s/m", "-" for non-dimensional)
  double default_value = 0.0;    ///< value when the effect is switched on and not calibrated
  double min = 0.0;              ///< physical lower bound (also the calibration bound)
  double max = 0.0;              ///< physical upper bound (also the calibration bound)
  std::string_view description;  ///< what it is and where the default comes from
  bool whole = false;            ///< a count: only whole numbers (calibration rounds to them)
};

/// One candidate effect. Every effect is off by default; switching it on uses the defaults below.
struct EffectEntry {
  std::string_view name;       ///< key ("root_anchorage")
  std::string_view summary;    ///< one line: what physics it adds
  std::string_view reference;  ///< the paper(s) behind the kernel's formula
  std::span<const EffectParam> params;
  /// Its kernel draws random numbers of its own (from the bed's seed: a root bundle's breaking strains),
  /// so two pulls on two beds differ by more than their soil does. diagnose pulls such a candidate on every
  /// bed of the model's spread and judges the mean of those pulls against their own spread.
  bool random_draws = false;
};

/// The default of parameter `name`; used to give the typed parameter structs their defaults from the
/// table, so the two cannot disagree. In a constant expression a missing name fails to compile.
constexpr double param_default(std::span<const EffectParam> params, std::string_view name) {
  for (const auto& p : params)
    if (p.name == name) return p.default_value;
  throw "effect parameter not in its table";  // NOLINT: reached only in constant evaluation by mistake
}

}  // namespace plantdem::effects
