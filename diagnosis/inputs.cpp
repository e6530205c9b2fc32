// Command-line inputs of the diagnosis loop (see inputs.hpp).
#include "diagnosis/inputs.hpp"

#include <cmath>
#include <cstdlib>

#include "solver/error.hpp"

namespace plantdem::diagnosis {

std::vector<analysis::Recording> load_measured(const std::vector<std::string>& files) {
  if (files.empty()) throw InputError("--measured", "no measured curve given", "pass one or more bench CSVs");
  std::vector<analysis::Recording> out;
  for (const auto& f : files) {
    auto r = analysis::load_recording(f, "measured");
    if (!(r.condition.pull_speed > 0) || r.condition.pull_speed > 5.0)
      throw InputError(f + ":" + std::to_string(r.condition_line),
                       "pull speed " + std::to_string(r.condition.pull_speed) + " m/s cannot be simulated",
                       "give the bench's pull speed in m/s (paper: 0.1-0.5), e.g. '# pull_speed_m_s = 0.3'");
    if (r.t.size() < 16)
      throw InputError(f, "only " + std::to_string(r.t.size()) + " samples",
                       "give the whole pull (the bench records at 1 kHz or more)");
    out.push_back(std::move(r));
  }
  std::vector<const analysis::Recording*> all;
  for (const auto& r : out) all.push_back(&r);
  analysis::check_consistent_units(all);
  return out;
}

std::map<std::string, std::map<std::string, double>> parse_effect_assignments(const std::vector<std::string>& items,
                                                                               const std::string& where) {
  std::map<std::string, std::map<std::string, double>> out;
  for (const auto& s : items) {
    const auto eq = s.find('='), dot = s.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
      throw InputError(where, "'" + s + "' is not EFFECT.PARAM=VALUE", "write e.g. viscous_drag.coefficient=40");
    const std::string val = s.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError(where, "'" + val + "' in '" + s + "' is not a number", "give the value in SI units");
    out[s.substr(0, dot)][s.substr(dot + 1, eq - dot - 1)] = v;
  }
  return out;
}

}  // namespace plantdem::diagnosis
