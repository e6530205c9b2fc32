// add-effect's calibration with NLopt's BOBYQA (see calibrate.hpp for the rationale).
#include "diagnosis/calibrate.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "effects/effect_table.hpp"
#include "solver/error.hpp"

namespace plantdem::diagnosis {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct Coord {
  std::string name;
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

const char* nlopt_reason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "objective reached the stop value";
    case nlopt::FTOL_REACHED: return "objective tolerance reached";
    case nlopt::XTOL_REACHED: return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation budget used";
    case nlopt::MAXTIME_REACHED: return "time budget used";
    default: return "stopped";
  }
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

ErrorSummary evaluate(const std::vector<analysis::Recording>& measured, const pull::Variant& v, const Simulator& sim,
                      const analysis::CompareOptions& opt) {
  std::vector<SimRequest> req;
  for (const auto& c : conditions_of(measured)) req.push_back({v, c});
  return pooled_error(measured, sim(req), opt);
}

CalibrationResult calibrate_effect(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                                   const std::string& effect, const Simulator& sim, const CalibrationOptions& opt) {
  const auto& entry = effects::find_effect(effect, "add-effect NAME");
  for (const auto& e : base.effects)
    if (e.name == effect)
      throw InputError("--model", "the model already has " + effect + " switched on",
                       "add another effect, or start from the model's parent");
  if (opt.max_evaluations < 1) throw InputError("--max-evaluations", "must be at least 1", "give e.g. 40");
  const EffectProbe probe = effect_probe(effect);
  CalibrationResult res;
  res.effect = effect;
  res.setting.name = effect;
  // Start: the probe, then the given start values; every parameter set explicitly, so the model records them.
  for (const auto& p : entry.params) res.setting.params[std::string(p.name)] = p.default_value;
  for (const auto& [k, v] : probe.probe) res.setting.params[k] = v;
  for (const auto& [k, v] : opt.start) {
    const auto& p = effects::find_param(entry, k, "--start");
    effects::check_param_value(entry, p, v, "--start");
    res.setting.params[k] = v;
  }
  std::vector<std::string> names = opt.params.empty() ? probe.calibrate : opt.params;
  std::vector<Coord> coords;
  for (const auto& n : names) {
    const auto& p = effects::find_param(entry, n, "--params");
    if (!(p.max > p.min)) continue;
    coords.push_back({n, p.min, p.max, spans_decades(p.min, p.max), p.whole});
  }
  if (coords.empty())
    throw InputError("--params", effect + " has no parameter with a range to calibrate",
                     "name parameters of the effect (plantdem effects lists them)");

  res.before = evaluate(measured, base, sim, opt.compare);
  if (opt.progress) opt.progress("model as it is: RMSE " + fmt("%.4g", res.before.rmse) + " N");

  pull::Variant v = base;
  v.effects.push_back(res.setting);
  auto& setting = v.effects.back();
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_u;
  ErrorSummary best_err;
  std::exception_ptr failure;
  int evals = 0;

  const auto n = static_cast<unsigned>(coords.size());
  nlopt::opt o(nlopt::LN_BOBYQA, n);
  std::vector<double> lo(n, 0.0), hi(n, 1.0), u(n), step(n);
  for (unsigned i = 0; i < n; ++i) {
    u[i] = std::clamp(coords[i].to_unit(setting.params.at(coords[i].name)), 0.0, 1.0);
    // The first step must stay inside [0, 1] on the side BOBYQA steps to.
    step[i] = std::min(opt.initial_step, std::max(u[i], 1.0 - u[i]));
  }
  struct Ctx {
    std::function<double(const std::vector<double>&)> f;
  } ctx;
  ctx.f = [&](const std::vector<double>& x) -> double {
    if (failure) return best;
    for (unsigned i = 0; i < n; ++i) setting.params[coords[i].name] = coords[i].from_unit(x[i]);
    try {
      const ErrorSummary e = evaluate(measured, v, sim, opt.compare);
      ++evals;
      if (e.rmse < best) best = e.rmse, best_u = x, best_err = e;
      if (opt.progress) {
        std::string line = "evaluation " + std::to_string(evals) + "/" + std::to_string(opt.max_evaluations) + ":";
        for (unsigned i = 0; i < n; ++i) line += " " + coords[i].name + " = " + fmt("%.4g", setting.params[coords[i].name]);
        opt.progress(line + ", RMSE " + fmt("%.4g", e.rmse) + " N (best " + fmt("%.4g", best) + ")");
      }
      return e.rmse;
    } catch (...) {
      failure = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  o.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* d) { return static_cast<Ctx*>(d)->f(x); }, &ctx);
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_initial_step(step);
  o.set_xtol_abs(opt.xtol);
  o.set_maxeval(opt.max_evaluations);
  double fmin = 0;
  try {
    res.stop_reason = nlopt_reason(o.optimize(u, fmin));
  } catch (const nlopt::roundoff_limited&) {
    res.stop_reason = "round-off limited (objective flat at the tolerance)";
  } catch (const nlopt::forced_stop&) {
    res.stop_reason = "stopped";
  }
  if (failure) std::rethrow_exception(failure);
  if (best_u.empty()) throw StageError("add-effect", "the optimiser evaluated no point");
  for (unsigned i = 0; i < n; ++i) {
    const double val = coords[i].from_unit(best_u[i]);
    res.setting.params[coords[i].name] = val;
    res.params[coords[i].name] = val;
  }
  res.after = best_err;
  res.evaluations = evals;
  return res;
}

}  // namespace plantdem::diagnosis
