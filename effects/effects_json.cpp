#include "effects/effects_json.hpp"

#include <string>

#include "effects/effect_table.hpp"

namespace plantdem::effects {

nlohmann::json effects_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : effect_table()) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& p : e.params)
      params.push_back({{"name", std::string(p.name)},
                        {"unit", std::string(p.unit)},
                        {"default", p.default_value},
                        {"min", p.min},
                        {"max", p.max},
                        {"description", std::string(p.description)},
                        {"whole", p.whole}});
    list.push_back({{"name", std::string(e.name)},
                    {"summary", std::string(e.summary)},
                    {"reference", std::string(e.reference)},
                    {"params", params}});
  }
  return {{"effects", list}};
}

}  // namespace plantdem::effects
