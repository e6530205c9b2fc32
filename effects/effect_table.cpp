#include "effects/effect_table.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "solver/error.hpp"

namespace plantdem::effects {

const EffectEntry& find_effect(std::string_view name, std::string_view where) {
  for (const auto& e : kEffects)
    if (e.name == name) return e;
  std::string known;
  for (const auto& e : kEffects) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw InputError(std::string(where), "unknown effect '" + std::string(name) + "'",
                   "use one of: " + known + " (`plantdem effects` lists them)");
}

const EffectParam& find_param(const EffectEntry& effect, std::string_view name, std::string_view where) {
  for (const auto& p : effect.params)
    if (p.name == name) return p;
  std::string known;
  for (const auto& p : effect.params) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw InputError(std::string(where),
                   "effect '" + std::string(effect.name) + "' has no parameter '" + std::string(name) + "'",
                   "use one of: " + known);
}

void check_param_value(const EffectEntry& effect, const EffectParam& param, double value,
                       std::string_view where) {
  if (std::isfinite(value) && value >= param.min && value <= param.max) return;
  std::ostringstream problem, fix;
  problem << std::string(effect.name) << "." << std::string(param.name) << " = " << value << " "
          << std::string(param.unit) << " is outside its range";
  fix << "give a value in [" << param.min << ", " << param.max << "] " << std::string(param.unit);
  throw InputError(std::string(where), problem.str(), fix.str());
}

}  // namespace plantdem::effects
