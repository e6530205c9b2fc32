// Candidate effects and model parameters as variants to simulate (see candidates.hpp for the rationale).
#include "diagnosis/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "effects/effect_table.hpp"
#include "solver/error.hpp"

namespace plantdem::diagnosis {

namespace {

// One row per effect whose table defaults leave it switched off or too weak to see. Probe values sit
// well inside each range, strong enough to stand above bench noise in a quick pull:
// - root_anchorage: the default 20 fibres (about 10 N each at the Weibull strain scale); force is
//   proportional to the number of fibres, so the amplitude estimates it linearly from 0.
// - capillary_cohesion: saturation 0.25, near the top of the pendular range (0.3). A weak probe's
//   signature is mostly the trajectory's own sensitivity (a quick pull with any change in it diverges
//   by ~0.7 N RMS), and scaling it up to a stronger truth scales that up too: the default 0.1 explained
//   18 % of a 0.2 truth's residual.
// - viscous_drag: c = 40 N s/m, 12 N at 0.3 m/s (a fifth of the range's 200).
// - petiole_viscoelasticity: half the stiffness relaxing in 0.1 s, the time scale of a breakout.
// - velocity_friction: mu_k = 0.4 against the paper's mu_s = 0.6135 (the null).
// - measurement_chain: a 20 Hz load-cell low-pass; it vanishes as the cut-off goes to the range's 5 kHz.
//   On a curve smooth at the filter's scale a first-order lag changes the record by -tau dF/dt, with
//   tau = 1 / (2 pi f_c), so the amplitude is linear in 1 / f_c (inverse). In log coordinates a 15 Hz
//   truth's amplitude (~1.25 in a quick pull) read as 4.9 Hz; in 1 / f_c it reads as ~16 Hz.
const std::vector<EffectProbe>& probe_table() {
  static const std::vector<EffectProbe> t = {
      {"root_anchorage", "fibres", 0.0, {}, {"fibres"}},
      {"capillary_cohesion", "saturation", 0.0, {{"saturation", 0.25}}, {"saturation"}},
      {"viscous_drag", "coefficient", 0.0, {{"coefficient", 40.0}}, {"coefficient"}},
      {"petiole_viscoelasticity", "relaxed_ratio", 1.0, {{"relaxed_ratio", 0.5}, {"relaxation_time", 0.1}},
       {"relaxed_ratio", "relaxation_time"}},
      {"velocity_friction", "kinetic_friction", 0.6135, {{"kinetic_friction", 0.4}}, {"kinetic_friction"}},
      {"measurement_chain", "cutoff", 5000.0, {{"cutoff", 20.0}}, {"cutoff"}, true},
  };
  return t;
}

bool has_effect(const pull::Variant& v, const std::string& name) {
  return std::any_of(v.effects.begin(), v.effects.end(), [&](const auto& e) { return e.name == name; });
}

}  // namespace

EffectProbe effect_probe(const std::string& effect) {
  const auto& entry = effects::find_effect(effect, "effect name");
  for (const auto& p : probe_table())
    if (effect == p.effect) return p;
  EffectProbe p{};
  p.effect = entry.name.data();  // table names are string literals: NUL-terminated
  p.strength = entry.params.empty() ? "" : entry.params.front().name.data();
  p.null_value = entry.params.empty() ? 0.0 : entry.params.front().min;
  for (const auto& q : entry.params) p.calibrate.emplace_back(q.name);
  return p;
}

bool spans_decades(double min, double max) { return min > 0 && max >= 100.0 * min; }

namespace {

// The coordinates in which a candidate's amplitude is linear in its strength (candidates.hpp).
enum class Coordinates { linear, log, inverse };

Coordinates coordinates_of(const Candidate& c) {
  if (c.null_value > 0 && c.probe_value > 0) {
    if (c.inverse) return Coordinates::inverse;
    if (c.log_scale) return Coordinates::log;
  }
  return Coordinates::linear;
}

double to_coordinate(Coordinates k, double v) {
  switch (k) {
    case Coordinates::inverse: return 1.0 / v;
    case Coordinates::log: return std::log(v);
    default: return v;
  }
}

}  // namespace

double Candidate::estimate(double amplitude) const {
  if (estimate_param.empty()) return 0.0;
  const Coordinates k = coordinates_of(*this);
  const double c0 = to_coordinate(k, null_value);
  const double c = c0 + amplitude * (to_coordinate(k, probe_value) - c0);
  double v = c;
  if (k == Coordinates::log) v = std::exp(c);
  if (k == Coordinates::inverse) v = c > 0.0 ? 1.0 / c : max;  // 1 / value past 0: beyond the largest value
  return std::clamp(v, min, max);
}

std::pair<double, double> Candidate::amplitude_range() const {
  const double inf = std::numeric_limits<double>::infinity();
  const double floor = kind == CandidateKind::effect ? 0.0 : -inf;
  if (estimate_param.empty() || !(max > min) || probe_value == null_value) return {floor, inf};
  Coordinates k = coordinates_of(*this);
  if (!(min > 0)) k = Coordinates::linear;  // the range's end at 0 has no log or inverse
  const double c0 = to_coordinate(k, null_value), c1 = to_coordinate(k, probe_value);
  const auto amp = [&](double v) { return (to_coordinate(k, v) - c0) / (c1 - c0); };
  double a = amp(min), b = amp(max);
  if (a > b) std::swap(a, b);
  // An effect's null (switched off) is always allowed, below a range that starts at 1 root.
  if (kind == CandidateKind::effect) return {0.0, std::max(b, 0.0)};
  return {std::max(a, floor), b};
}

double Candidate::value_at(double amplitude) const {
  const double v = estimate(amplitude);
  return whole ? std::clamp(std::round(v), std::ceil(min), std::floor(max)) : v;
}

pull::Variant Candidate::at(double amplitude) const {
  pull::Variant v = variant;
  if (estimate_param.empty()) return v;
  const double value = value_at(amplitude);
  if (kind == CandidateKind::param) {
    v.params[target] = value;
    return v;
  }
  for (auto& e : v.effects)
    if (e.name == target) e.params[estimate_param] = value;
  return v;
}

bool draws_at_random(const pull::Variant& v) {
  for (const auto& e : v.effects)
    if (effects::find_effect(e.name).random_draws) return true;
  return false;
}

std::vector<pull::Variant> on_beds(const pull::Variant& v, const std::vector<std::uint64_t>& seeds) {
  std::vector<pull::Variant> out(seeds.size(), v);
  for (std::size_t k = 0; k < seeds.size(); ++k) out[k].bed_seed = seeds[k];
  return out;
}

pull::Variant combine(const pull::Variant& a, const pull::Variant& b) {
  pull::Variant v = a;
  for (const auto& e : b.effects)
    if (!has_effect(v, e.name)) v.effects.push_back(e);
  for (const auto& [k, x] : b.params) v.params[k] = x;
  return v;
}

std::vector<Candidate> effect_candidates(const pull::Variant& base, const std::vector<std::string>& names,
                                         const std::map<std::string, std::map<std::string, double>>& probe_overrides,
                                         const std::string& where) {
  std::vector<std::string> list = names;
  if (list.empty())
    for (const auto& e : effects::effect_table()) list.emplace_back(e.name);
  for (const auto& [eff, _] : probe_overrides)
    if (std::find(list.begin(), list.end(), eff) == list.end())
      throw InputError(where, "a probe is set for " + eff + ", which is not among the candidates",
                       "add it to --effects or drop the --probe");
  std::vector<Candidate> out;
  std::set<std::string> seen;
  for (const auto& name : list) {
    const auto& entry = effects::find_effect(name, where);
    if (!seen.insert(name).second) continue;
    if (has_effect(base, name)) continue;  // the model has it already: not a missing effect
    const EffectProbe probe = effect_probe(name);
    pull::EffectSetting s{name, probe.probe};
    if (auto it = probe_overrides.find(name); it != probe_overrides.end())
      for (const auto& [k, v] : it->second) {
        const auto& prm = effects::find_param(entry, k, where);
        effects::check_param_value(entry, prm, v, where);
        s.params[k] = v;
      }
    Candidate c;
    c.name = name;
    c.kind = CandidateKind::effect;
    c.target = name;
    c.variant = base;
    c.variant.effects.push_back(s);
    if (probe.strength && *probe.strength) {
      const auto& prm = effects::find_param(entry, probe.strength, where);
      c.estimate_param = prm.name;
      c.unit = prm.unit;
      c.min = prm.min, c.max = prm.max;
      c.null_value = probe.null_value;
      c.probe_value = s.params.count(c.estimate_param) ? s.params.at(c.estimate_param) : prm.default_value;
      // Log coordinates only where the null is itself a positive value (a cut-off frequency going to its
      // upper bound); a strength that vanishes at 0 (fibre count, drag coefficient) scales linearly.
      c.log_scale = spans_decades(prm.min, prm.max) && c.null_value > 0;
      c.inverse = probe.inverse;
      c.whole = prm.whole;
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<Candidate> param_candidates(const pull::Variant& base, const std::vector<pull::ModelParam>& params,
                                        const std::map<std::string, double>& values) {
  std::vector<Candidate> out;
  for (const auto& p : params) {
    if (base.params.count(p.name)) continue;  // already changed by the base variant: its value is the model's
    const auto it = values.find(p.name);
    if (it == values.end()) continue;
    const double v = it->second;
    double probe = v * 1.25;
    if (probe > p.max || probe < p.min) probe = v * 0.8;
    if (probe > p.max || probe < p.min || probe == v) continue;  // no room to move: cannot be a cause
    Candidate c;
    c.name = "param:" + p.name;
    c.kind = CandidateKind::param;
    c.target = p.name;
    c.variant = base;
    c.variant.params[p.name] = probe;
    c.estimate_param = p.name;
    c.unit = p.unit;
    c.min = p.min, c.max = p.max;
    c.null_value = v;
    c.probe_value = probe;
    c.log_scale = spans_decades(p.min, p.max) && v > 0;
    out.push_back(std::move(c));
  }
  return out;
}

analysis::CompareOptions loop_compare_options() {
  analysis::CompareOptions o;
  o.align.shift_resolution = 1e-4;
  return o;
}

analysis::CurveJob curve_job(const pull::Variant& v, const analysis::PullCondition& c) {
  return {v.effects, v.params, c, v.bed_seed};
}

}  // namespace plantdem::diagnosis
