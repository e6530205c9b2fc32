#pragma once
// The one table of candidate physical effects: each effect is named in one place, so nothing else keeps
// a list of them to fall out of step (solver/contact/law_table.hpp does the same for contact laws).
// Every effect is off by default and lives in one file of effects/ with a pure kernel (no World);
// `plantdem effects`, diagnose, add-effect and synth-bench find effects only through this table.
//
// Adding an effect: write effects/NAME.hpp (+ .cpp) with its kernel, its parameter array and its
// EffectEntry (formula source, parameters with units, defaults and ranges), add one row below, and add
// its closed-form case to tests/validation/test_effects.cpp.
#include <array>
#include <span>
#include <string_view>

#include "effects/capillary_cohesion.hpp"
#include "effects/effect_param.hpp"
#include "effects/measurement_chain.hpp"
#include "effects/petiole_viscoelasticity.hpp"
#include "effects/root_anchorage.hpp"
#include "effects/velocity_friction.hpp"
#include "effects/viscous_drag.hpp"

namespace plantdem::effects {

inline constexpr auto kEffects = std::to_array<EffectEntry>({
    kRootAnchorage,
    kCapillaryCohesion,
    kViscousDrag,
    kPetioleViscoelasticity,
    kVelocityFriction,
    kMeasurementChain,
});

/// Every effect, in table order.
inline std::span<const EffectEntry> effect_table() { return kEffects; }

/// The effect called `name`; InputError (where = `where`, e.g. "--effect" or "model.h5") listing the
/// known names when there is none.
const EffectEntry& find_effect(std::string_view name, std::string_view where = "effect name");

/// The parameter `name` of `effect`; InputError listing the effect's parameters when there is none.
const EffectParam& find_param(const EffectEntry& effect, std::string_view name,
                              std::string_view where = "effect parameter");

/// Throws InputError naming `where`, the effect, the parameter and its range when `value` is not finite
/// or outside [min, max].
void check_param_value(const EffectEntry& effect, const EffectParam& param, double value,
                       std::string_view where = "effect parameter");

}  // namespace plantdem::effects
