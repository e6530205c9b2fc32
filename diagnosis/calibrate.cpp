// add-effect's calibration with NLopt's BOBYQA (see calibrate.hpp for the rationale).
#include "diagnosis/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "effects/effect_table.hpp"
#include "solver/error.hpp"
#include "support/bobyqa.hpp"
#include "support/format.hpp"

namespace plantdem::diagnosis {

using support::format_number;

namespace {

struct Coord {
  std::string name;        ///< key in CalibrationResult::params: PARAM, or EFFECT.PARAM with several effects
  std::size_t effect = 0;  ///< into the settings
  std::string param;       ///< the effect's parameter
  double min, max;
  bool log;
  bool whole;  ///< a count: values round to whole numbers
  double to_unit(double v) const {
    return log ? (std::log(v) - std::log(min)) / (std::log(max) - std::log(min)) : (v - min) / (max - min);
  }
  double from_unit(double u) const {
    u = std::clamp(u, 0.0, 1.0);
    const double v = log ? std::exp(std::log(min) + u * (std::log(max) - std::log(min))) : min + u * (max - min);
    return whole ? std::clamp(std::round(v), std::ceil(min), std::floor(max)) : v;
  }
};

/// The stop reason add-effect reports; NLopt's own failures are errors.
std::string stop_reason(const support::BobyqaResult& r) {
  using S = support::BobyqaStop;
  switch (r.stop) {
    case S::success:
      return "success";
    case S::stopval_reached:
      return "objective reached the stop value";
    case S::ftol_reached:
      return "objective tolerance reached";
    case S::xtol_reached:
      return "parameter tolerance reached";
    case S::maxeval_reached:
      return "evaluation budget used";
    case S::maxtime_reached:
      return "time budget used";
    case S::roundoff_limited:
      return "round-off limited (objective flat at the tolerance)";
    case S::forced_stop:
      return "stopped";
    case S::failure:
    case S::invalid_args:
    case S::out_of_memory:
      break;
  }
  throw StageError("add-effect", "NLopt failed: " + r.stop_text);
}

/// `key` of a --params or --start entry for effect `entry`: "PARAM", or "EFFECT.PARAM" (required when
/// several effects are calibrated). Returns the parameter's name, or "" when the key is another effect's.
std::string own_param(const std::string& key, const effects::EffectEntry& entry, bool several, const char* where) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) {
    if (several)
      throw InputError(where, "'" + key + "' does not say which effect it belongs to",
                       "write EFFECT.PARAM, e.g. viscous_drag.coefficient, when several effects are added");
    return key;
  }
  return key.substr(0, dot) == entry.name ? key.substr(dot + 1) : std::string();
}

/// The effect's setting at the start: every parameter at its table default, then the probe's values,
/// then the given start values (each checked), so the model records every one.
EffectSetting start_setting(const effects::EffectEntry& entry, const EffectProbe& probe,
                            const CalibrationOptions& opt, bool several) {
  EffectSetting setting;
  setting.name = std::string(entry.name);
  for (const auto& p : entry.params) setting.params[std::string(p.name)] = p.default_value;
  for (const auto& [k, v] : probe.probe) setting.params[k] = v;
  for (const auto& [key, v] : opt.start) {
    const std::string k = own_param(key, entry, several, "--start");
    if (k.empty()) continue;
    const auto& p = effects::find_param(entry, k, "--start");
    effects::check_param_value(entry, p, v, "--start");
    setting.params[k] = v;
  }
  return setting;
}

/// The coordinates of the parameters to fit (each probe's calibrate list by default); a parameter
/// without a range is left at its start.
std::vector<Coord> fit_coords(const std::vector<const effects::EffectEntry*>& entries,
                              const std::vector<EffectProbe>& probes, const CalibrationOptions& opt) {
  const bool several = entries.size() > 1;
  std::vector<Coord> coords;
  for (const auto& key : opt.params) {
    bool owned = false;
    for (const auto* entry : entries) owned = owned || !own_param(key, *entry, several, "--params").empty();
    if (!owned)
      throw InputError("--params", "'" + key + "' names none of the effects being added",
                       "write EFFECT.PARAM for one of them (plantdem effects lists the parameters)");
  }
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const auto& entry = *entries[k];
    std::vector<std::string> names;
    if (opt.params.empty()) names = probes[k].calibrate;
    for (const auto& key : opt.params)
      if (const std::string p = own_param(key, entry, several, "--params"); !p.empty()) names.push_back(p);
    for (const auto& n : names) {
      const auto& p = effects::find_param(entry, n, "--params");
      if (!(p.max > p.min)) continue;
      coords.push_back({several ? std::string(entry.name) + "." + n : n, k, n, p.min, p.max,
                        spans_decades(p.min, p.max), p.whole});
    }
  }
  if (coords.empty())
    throw InputError("--params", "no parameter with a range to calibrate",
                     "name parameters of the effect (plantdem effects lists them)");
  return coords;
}

}  // namespace

ErrorSummary pooled_error(const std::vector<analysis::Recording>& measured,
                          const std::vector<analysis::Recording>& runs, const analysis::CompareOptions& opt) {
  const auto conds = conditions_of(measured);
  if (runs.size() != conds.size())
    throw StageError("calibrate", "got " + std::to_string(runs.size()) + " runs for " + std::to_string(conds.size()) +
                                      " conditions");
  ErrorSummary e;
  std::vector<double> se(conds.size(), 0.0), n(conds.size(), 0.0), nz(conds.size(), 0.0), nc(conds.size(), 0.0);
  for (const auto& m : measured) {
    const auto ci = static_cast<std::size_t>(std::find(conds.begin(), conds.end(), m.condition) - conds.begin());
    const auto cc = analysis::compare_curve(m, runs[ci], opt);
    for (const auto& ch : cc.channels) {
      const double k = static_cast<double>(ch.metrics.samples);
      se[ci] += ch.metrics.rmse * ch.metrics.rmse * k;
      n[ci] += k;
      nz[ci] += ch.noise * ch.noise;
      nc[ci] += 1;
    }
  }
  double tse = 0, tn = 0, tnz = 0, tnc = 0;
  for (std::size_t i = 0; i < conds.size(); ++i) {
    e.labels.push_back(conds[i].label(true));
    e.rmse_by_condition.push_back(n[i] > 0 ? std::sqrt(se[i] / n[i]) : 0.0);
    e.noise_by_condition.push_back(nc[i] > 0 ? std::sqrt(nz[i] / nc[i]) : 0.0);
    tse += se[i], tn += n[i], tnz += nz[i], tnc += nc[i];
  }
  e.rmse = tn > 0 ? std::sqrt(tse / tn) : 0.0;
  e.noise = tnc > 0 ? std::sqrt(tnz / tnc) : 0.0;
  return e;
}

ErrorSummary evaluate(const std::vector<analysis::Recording>& measured, const pull::Variant& v,
                      const analysis::CurveModel& sim, const analysis::CompareOptions& opt) {
  std::vector<analysis::CurveJob> req;
  for (const auto& c : conditions_of(measured)) req.push_back(curve_job(v, c));
  return pooled_error(measured, sim.run(req), opt);
}

namespace {

/// BOBYQA over the unit coordinates from the start setting; `res` gets the best point seen, its error,
/// the evaluation count and the stop reason.
void fit_effect(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                const std::vector<Coord>& coords, const analysis::CurveModel& sim,
                const CalibrationOptions& opt, CalibrationResult& res) {
  pull::Variant v = base;
  const std::size_t first = v.effects.size();
  for (const auto& st : res.settings) v.effects.push_back(st);
  auto param = [&](const Coord& c) -> double& { return v.effects[first + c.effect].params[c.param]; };
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_u;
  ErrorSummary best_err;
  int evals = 0;

  const std::size_t n = coords.size();
  support::BobyqaSettings s;
  s.lower.assign(n, 0.0);
  s.upper.assign(n, 1.0);
  s.initial_step.resize(n);
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = std::clamp(coords[i].to_unit(param(coords[i])), 0.0, 1.0);
    // The first step must stay inside [0, 1] on the side BOBYQA steps to.
    s.initial_step[i] = std::min(opt.initial_step, std::max(u[i], 1.0 - u[i]));
  }
  s.xtol_abs = opt.xtol;
  s.max_evaluations = opt.max_evaluations;
  auto objective = [&](const std::vector<double>& x) -> double {
    for (std::size_t i = 0; i < n; ++i) param(coords[i]) = coords[i].from_unit(x[i]);
    const ErrorSummary e = evaluate(measured, v, sim, opt.compare);
    ++evals;
    if (e.rmse < best) best = e.rmse, best_u = x, best_err = e;
    if (opt.progress) {
      std::string line =
          "evaluation " + std::to_string(evals) + "/" + std::to_string(opt.max_evaluations) + ":";
      for (std::size_t i = 0; i < n; ++i)
        line += " " + coords[i].name + " = " + format_number("%.4g", param(coords[i]));
      opt.progress(line + ", RMSE " + format_number("%.4g", e.rmse) + " N (best " +
                   format_number("%.4g", best) + ")");
    }
    return e.rmse;
  };
  res.stop_reason = stop_reason(support::bobyqa(objective, std::move(u), s));
  if (best_u.empty()) throw StageError("add-effect", "the optimiser evaluated no point");
  for (std::size_t i = 0; i < n; ++i) {
    const double val = coords[i].from_unit(best_u[i]);
    res.settings[coords[i].effect].params[coords[i].param] = val;
    res.params[coords[i].name] = val;
  }
  res.after = best_err;
  res.evaluations = evals;
}

}  // namespace

CalibrationResult calibrate_effects(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                                    const std::vector<std::string>& effects, const analysis::CurveModel& sim,
                                    const CalibrationOptions& opt) {
  if (effects.empty()) throw InputError("add-effect NAME", "no effect named", "name the effect to add, e.g. viscous_drag");
  std::vector<const effects::EffectEntry*> entries;
  std::vector<EffectProbe> probes;
  for (const auto& effect : effects) {
    entries.push_back(&effects::find_effect(effect, "add-effect NAME"));
    for (const auto& e : base.effects)
      if (e.name == effect)
        throw InputError("--model", "the model already has " + effect + " switched on",
                         "add another effect, or start from the model's parent");
    if (std::count(effects.begin(), effects.end(), effect) > 1)
      throw InputError("add-effect NAME", "effect '" + effect + "' is named twice", "name each effect once");
    probes.push_back(effect_probe(effect));
  }
  if (opt.max_evaluations < 1) throw InputError("--max-evaluations", "must be at least 1", "give e.g. 40");
  for (const auto& [key, _] : opt.start) {
    bool owned = false;
    for (const auto* entry : entries) owned = owned || !own_param(key, *entry, effects.size() > 1, "--start").empty();
    if (!owned)
      throw InputError("--start", "'" + key + "' names none of the effects being added",
                       "write PARAM=VALUE (EFFECT.PARAM=VALUE with several effects)");
  }
  CalibrationResult res;
  for (std::size_t k = 0; k < effects.size(); ++k) {
    res.effect += (k ? "," : "") + effects[k];
    res.settings.push_back(start_setting(*entries[k], probes[k], opt, effects.size() > 1));
  }
  const std::vector<Coord> coords = fit_coords(entries, probes, opt);

  res.before = evaluate(measured, base, sim, opt.compare);
  if (opt.progress) opt.progress("model as it is: RMSE " + format_number("%.4g", res.before.rmse) + " N");
  fit_effect(measured, base, coords, sim, opt, res);
  return res;
}

CalibrationResult calibrate_effect(const std::vector<analysis::Recording>& measured,
                                   const pull::Variant& base, const std::string& effect,
                                   const analysis::CurveModel& sim, const CalibrationOptions& opt) {
  return calibrate_effects(measured, base, {effect}, sim, opt);
}

}  // namespace plantdem::diagnosis
