#pragma once
// The one table of pull hooks: how each effect of effects/effect_table.hpp acts in a pull, keyed by the
// effect's name (the same pattern as effects/effect_table.hpp and solver/contact/law_table.hpp).
// EffectHooks (pull/effect_hooks.cpp) finds hooks only here.
//
// Adding an effect to the pull: its hook in pull/hooks/NAME.cpp (a class derived from EffectHook and a
// make_ function, plus a check_ function when the pull constrains its parameters beyond their ranges),
// one row below, one closed-form case in tests/validation/test_effect_hooks.cpp, and its line in
// docs/pull.md "Effects".
#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "pull/effect_hooks.hpp"

namespace plantdem::pull {

using HookMaker = std::unique_ptr<EffectHook> (*)(const EffectValues& v, const HookSite& site, const dem::World& w);
/// Throws InputError naming `where` for values a pull cannot use; nullptr: the table's ranges suffice.
using HookCheck = void (*)(const EffectValues& v, double sample_interval, const std::string& where);

struct HookEntry {
  std::string_view effect;  ///< name in effects/effect_table.hpp
  HookMaker make;
  HookCheck check;
  std::string_view wiring;  ///< how it acts in the pull, one line
};

std::unique_ptr<EffectHook> make_root_anchorage_hook(const EffectValues&, const HookSite&, const dem::World&);
void check_root_anchorage(const EffectValues&, double, const std::string&);
std::unique_ptr<EffectHook> make_capillary_cohesion_hook(const EffectValues&, const HookSite&, const dem::World&);
std::unique_ptr<EffectHook> make_viscous_drag_hook(const EffectValues&, const HookSite&, const dem::World&);
std::unique_ptr<EffectHook> make_petiole_viscoelasticity_hook(const EffectValues&, const HookSite&, const dem::World&);
std::unique_ptr<EffectHook> make_velocity_friction_hook(const EffectValues&, const HookSite&, const dem::World&);
std::unique_ptr<EffectHook> make_measurement_chain_hook(const EffectValues&, const HookSite&, const dem::World&);
void check_measurement_chain(const EffectValues&, double, const std::string&);

inline constexpr std::array<HookEntry, 6> kHooks = {{
    {"root_anchorage", make_root_anchorage_hook, check_root_anchorage,
     "fibre bundle from the corm to fixed anchors in the bed; extension = the corm's rise, force down on the corm"},
    {"capillary_cohesion", make_capillary_cohesion_hook, nullptr,
     "liquid bridges between soil-soil and soil-plant spheres within the rupture distance"},
    {"viscous_drag", make_viscous_drag_hook, nullptr,
     "drag on the corm from its vertical velocity, times the corm's buried volume fraction"},
    {"petiole_viscoelasticity", make_petiole_viscoelasticity_hook, nullptr,
     "the elastic plate-petiole normal force relaxes through a Maxwell arm (quasi-linear viscoelasticity)"},
    {"velocity_friction", make_velocity_friction_hook, nullptr,
     "plate-petiole friction coefficient set every step from the slip speed of the clamped petiole"},
    {"measurement_chain", make_measurement_chain_hook, check_measurement_chain,
     "resonance, low-pass and drift applied to the recorded F_L1, F_L2 and F_C (no change to the physics)"},
}};

/// The hook of effect `name`, or nullptr.
inline const HookEntry* find_hook(std::string_view name) {
  for (const HookEntry& h : kHooks)
    if (h.effect == name) return &h;
  return nullptr;
}

}  // namespace plantdem::pull
