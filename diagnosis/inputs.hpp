#pragma once
// What diagnose and add-effect read from the command line, checked before any simulation runs: the
// measured curves (analysis::load_recording: units, monotonic time, NaN cells, conditions; then one unit
// per quantity across files and a pull speed a simulation can run), and `--probe EFFECT.PARAM=VALUE`.
#include <map>
#include <string>
#include <vector>

#include "analysis/compare.hpp"

namespace plantdem::diagnosis {

/// Loads and checks every measured CSV. InputError naming the file and line (and the fix) for a bad one.
std::vector<analysis::Recording> load_measured(const std::vector<std::string>& files);

/// "EFFECT.PARAM=VALUE" assignments by effect and parameter; InputError naming `where` for a malformed one
/// (names are checked against the effects table by effect_candidates()).
std::map<std::string, std::map<std::string, double>> parse_effect_assignments(const std::vector<std::string>& items,
                                                                               const std::string& where);

}  // namespace plantdem::diagnosis
