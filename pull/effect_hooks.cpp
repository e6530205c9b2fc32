// Effects in a pull: validation, parameter resolution and the hooks' dispatch; see effect_hooks.hpp.
#include "pull/effect_hooks.hpp"

#include <algorithm>
#include <istream>
#include <ostream>
#include <set>

#include "effects/effect_table.hpp"
#include "pull/hooks/hook_io.hpp"
#include "pull/hooks/hook_table.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

std::vector<EffectSetting> pull_effects(const Model& plant, const std::vector<EffectSetting>& extra) {
  std::vector<EffectSetting> out = plant.effects;
  for (const EffectSetting& e : extra) {
    auto it = std::find_if(out.begin(), out.end(), [&](const EffectSetting& x) { return x.name == e.name; });
    if (it != out.end())
      *it = e;
    else
      out.push_back(e);
  }
  return out;
}

EffectValues resolve_effect(const EffectSetting& s, const std::string& where) {
  const effects::EffectEntry& e = effects::find_effect(s.name, where);
  for (const auto& [name, value] : s.params) {
    const effects::EffectParam& p = effects::find_param(e, name, where);
    effects::check_param_value(e, p, value, where);
  }
  EffectValues v;
  for (const effects::EffectParam& p : e.params) {
    const auto it = s.params.find(std::string(p.name));
    v[std::string(p.name)] = it != s.params.end() ? it->second : p.default_value;
  }
  return v;
}

void validate_effects(const std::vector<EffectSetting>& effects, double sample_interval,
                      const std::string& where) {
  std::set<std::string> seen;
  for (const EffectSetting& s : effects) {
    const EffectValues v = resolve_effect(s, where);
    if (!seen.insert(s.name).second)
      throw InputError(where, "effect '" + s.name + "' is switched on twice",
                       "name each effect once, with all its parameters");
    const HookEntry* h = find_hook(s.name);
    if (h == nullptr)
      throw InputError(where, "effect '" + s.name + "' has no pull hook (pull/hooks/hook_table.hpp)",
                       "leave it out of the pull, or add its hook");
    if (h->check) h->check(v, sample_interval, where);
  }
}

EffectHooks::EffectHooks(const std::vector<EffectSetting>& effects, const HookSite& site, dem::World& w) {
  for (const EffectSetting& s : effects) {
    const EffectValues v = resolve_effect(s, "effects");
    const HookEntry* h = find_hook(s.name);
    if (h == nullptr)
      throw InputError("effects", "effect '" + s.name + "' has no pull hook", "leave it out of the pull");
    hooks_.push_back(h->make(v, site, w));
    key_ += (key_.empty() ? "" : ";") + s.name;
    for (const auto& [name, value] : v) key_ += "," + name + "=" + support::exact(value);
  }
  if (hooks_.empty()) return;
  const dem::Particles& p = w.particles();
  base_force_ = p.f_ext;
  loads_.particle.assign(static_cast<size_t>(p.size()), dem::Vec3::Zero());
  loads_.geometry.assign(w.geometries().size(), dem::Vec3::Zero());
}

EffectHooks::EffectHooks(EffectHooks&&) noexcept = default;
EffectHooks& EffectHooks::operator=(EffectHooks&&) noexcept = default;
EffectHooks::~EffectHooks() = default;

void EffectHooks::before_step(dem::World& w) {
  if (hooks_.empty()) return;
  std::fill(loads_.particle.begin(), loads_.particle.end(), dem::Vec3::Zero());
  std::fill(loads_.geometry.begin(), loads_.geometry.end(), dem::Vec3::Zero());
  for (auto& h : hooks_) h->before_step(w, loads_);
  dem::Particles& p = w.particles_mutable();
  for (size_t i = 0; i < loads_.particle.size(); ++i) p.f_ext[i] = base_force_[i] + loads_.particle[i];
  for (size_t g = 0; g < loads_.geometry.size(); ++g)
    w.set_geometry_load(static_cast<int>(g), loads_.geometry[g]);
}

void EffectHooks::on_sample(ForceReading& r) {
  for (auto& h : hooks_) h->on_sample(r);
}

void EffectHooks::save_state(std::ostream& out) const {
  for (const auto& h : hooks_) h->save_state(out);
}

void EffectHooks::load_state(std::istream& in, const std::string& where) {
  for (auto& h : hooks_) h->load_state(in, where);
}

}  // namespace plantdem::pull
