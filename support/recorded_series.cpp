#include "support/recorded_series.hpp"

#include <algorithm>
#include <cmath>

#include "solver/error.hpp"  // InputError: header only, the standard library only
#include "support/format.hpp"

namespace plantdem::support {

namespace {

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-3 * std::max(std::abs(a), std::abs(b)) + 1e-12;
}

}  // namespace

bool PullCondition::operator==(const PullCondition& o) const {
  if (!close(pull_speed, o.pull_speed) || clamp_mode != o.clamp_mode) return false;
  return clamp_mode != ClampMode::fixed_force || close(clamp_force, o.clamp_force);
}

bool PullCondition::operator<(const PullCondition& o) const {
  if (!close(pull_speed, o.pull_speed)) return pull_speed < o.pull_speed;
  if (clamp_mode != o.clamp_mode) return clamp_mode < o.clamp_mode;
  if (clamp_mode == ClampMode::fixed_force && !close(clamp_force, o.clamp_force))
    return clamp_force < o.clamp_force;
  return false;
}

std::string PullCondition::label(bool with_clamp) const {
  std::string s = format_number("%g", pull_speed) + " m/s";
  if (with_clamp)
    s += clamp_mode == ClampMode::fixed_force ? ", " + format_number("%g", clamp_force) + " N clamp"
                                              : ", clamp until no slip";
  return s;
}

Series Recording::series(const std::string& quantity) const {
  const auto it = channels.find(quantity);
  if (it == channels.end())
    throw InputError(source + ":" + std::to_string(header_line), "no " + quantity + " channel",
                     "add the column");
  return Series{t, it->second};
}

}  // namespace plantdem::support
