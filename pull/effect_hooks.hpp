#pragma once
// Candidate physical effects (effects/effect_table.hpp) switched on in a pull: which ones, with which
// parameter values. run_pull applies each through its hook (see pull/protocol.cpp).
#include <map>
#include <string>
#include <vector>

namespace plantdem::pull {

/// One effect switched on, with parameter values by name (SI, as in the effects table); a parameter
/// not named takes its table default.
struct EffectSetting {
  std::string name;
  std::map<std::string, double> params;
};

}  // namespace plantdem::pull
