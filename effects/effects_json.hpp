#pragma once
// The effects table as JSON, for `plantdem effects --json` and scripts that drive the library:
// {"effects": [{"name", "summary", "reference", "params": [{"name", "unit", "default", "min", "max",
// "description"}]}]}, in table order.
#include <nlohmann/json.hpp>

namespace plantdem::effects {

nlohmann::json effects_json();

}  // namespace plantdem::effects
