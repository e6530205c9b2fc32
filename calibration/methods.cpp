#include "calibration/methods.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "analysis/designs.hpp"
#include "analysis/steepest_ascent.hpp"
#include "solver/error.hpp"
#include "support/bobyqa.hpp"
#include "support/format.hpp"

namespace plantdem::calibration {

using nlohmann::json;

namespace {

Point fixed_point(const Plan& plan) {
  Point x;
  for (const auto& p : plan.params) x.push_back(p.fixed);
  return x;
}

json eval_json(const Plan& plan, const Evaluation& e) {
  json params = json::object();
  for (std::size_t i = 0; i < plan.params.size(); ++i) params[plan.params[i].name] = e.x[i];
  return {{"params", params}, {"index", e.index}, {"R_C", e.r_c}, {"R_L", e.r_l}, {"NRMSE_C", e.nrmse_c},
          {"NRMSE_L", e.nrmse_l}, {"F_C", e.f_c}, {"F_L", e.f_l}};
}

json fit_json(const analysis::PolyFit& f, double optimum) {
  return {{"coefficients_from_constant", std::vector<double>(f.coeffs.data(), f.coeffs.data() + f.coeffs.size())},
          {"r_squared", f.r_squared},
          {"optimum_step", optimum},
          {"index_at_optimum", f.eval(optimum)}};
}

}  // namespace

std::vector<Sensitivity> sensitivity_at(Evaluator& ev, const Point& x, const Evaluation& at) {
  const Plan& plan = ev.plan();
  std::vector<Point> pts;
  for (std::size_t i = 0; i < plan.params.size(); ++i) {
    const auto& p = plan.params[i];
    const double h = 0.1 * (p.upper - p.lower);
    Point a = x, b = x;
    a[i] = std::min(p.upper, x[i] + h);
    b[i] = std::max(p.lower, x[i] - h);
    pts.push_back(a);
    pts.push_back(b);
  }
  const auto res = ev.evaluate(pts);
  std::vector<Sensitivity> out;
  for (std::size_t i = 0; i < plan.params.size(); ++i) {
    Sensitivity s;
    s.name = plan.params[i].name;
    s.delta_index = std::max(std::fabs(res[2 * i].index - at.index), std::fabs(res[2 * i + 1].index - at.index));
    s.identifiable = s.delta_index >= plan.flat_threshold;
    out.push_back(s);
  }
  return out;
}

MethodResult run_single_factor(Evaluator& ev) {
  const Plan& plan = ev.plan();
  const Point base = fixed_point(plan);
  std::vector<Point> pts;
  for (std::size_t i = 0; i < plan.params.size(); ++i)
    for (double l : plan.params[i].levels) {
      Point x = base;
      x[i] = l;
      pts.push_back(x);
    }
  const auto res = ev.evaluate(pts);
  MethodResult r;
  json factors = json::array();
  std::size_t k = 0;
  for (std::size_t i = 0; i < plan.params.size(); ++i) {
    const auto& p = plan.params[i];
    json levels = json::array();
    double lo = 1e300, hi = -1e300, best = -1e300, best_level = p.levels.front();
    for (double l : p.levels) {
      const Evaluation& e = res[k++];
      levels.push_back({{"value", l}, {"R_C", e.r_c}, {"R_L", e.r_l}, {"index", e.index}, {"F_C", e.f_c}, {"F_L", e.f_l}});
      lo = std::min(lo, e.index), hi = std::max(hi, e.index);
      if (e.index > best) best = e.index, best_level = l;
    }
    Sensitivity s{p.name, hi - lo, hi - lo >= plan.flat_threshold};
    r.sensitivity.push_back(s);
    json fixed = json::object();
    for (std::size_t j = 0; j < plan.params.size(); ++j)
      if (j != i) fixed[plan.params[j].name] = plan.params[j].fixed;
    factors.push_back({{"name", p.name}, {"unit", p.unit}, {"fixed", fixed}, {"levels", levels},
                       {"best_level", best_level}, {"index_range", hi - lo}});
  }
  r.result = {{"factors", factors}};
  r.simulations_method = ev.simulations();
  return r;
}

MethodResult run_plackett_burman(Evaluator& ev) {
  const Plan& plan = ev.plan();
  const auto design = analysis::plackett_burman_12();
  std::vector<Point> pts;
  for (const auto& row : design) {
    Point x;
    for (std::size_t i = 0; i < plan.params.size(); ++i)
      x.push_back(row[i] > 0 ? plan.params[i].upper : plan.params[i].lower);
    pts.push_back(x);
  }
  const auto res = ev.evaluate(pts);
  std::vector<std::string> names;
  for (const auto& p : plan.params) names.push_back(p.name);
  std::vector<double> rc, rl, ix;
  json runs = json::array();
  for (std::size_t k = 0; k < res.size(); ++k) {
    rc.push_back(res[k].r_c), rl.push_back(res[k].r_l), ix.push_back(res[k].index);
    std::vector<int> levels(design[k].begin(), design[k].begin() + static_cast<long>(plan.params.size()));
    runs.push_back({{"run", k + 1}, {"levels", levels}, {"R_C", res[k].r_c}, {"R_L", res[k].r_l}, {"index", res[k].index}});
  }
  auto effects = [&](const std::vector<double>& y) {
    json a = json::array();
    for (const auto& e : analysis::plackett_burman_effects(names, y, plan.alpha))
      a.push_back({{"name", e.name}, {"effect", e.effect}, {"t", e.t}, {"p", e.p}, {"significant", e.significant}});
    return a;
  };
  MethodResult r;
  const json e_ix = effects(ix);
  json significant = json::array();
  for (const auto& e : e_ix)
    if (e["significant"].get<bool>()) significant.push_back(e["name"]);
  r.result = {{"runs", runs},
              {"alpha", plan.alpha},
              {"dummy_columns", 11 - plan.params.size()},
              {"effects", {{"R_C", effects(rc)}, {"R_L", effects(rl)}, {"index", e_ix}}},
              {"significant_on_index", significant}};
  for (const auto& e : e_ix)
    r.sensitivity.push_back({e["name"].get<std::string>(), std::fabs(e["effect"].get<double>()), e["significant"].get<bool>()});
  r.simulations_method = ev.simulations();
  return r;
}

MethodResult run_steepest_ascent(Evaluator& ev) {
  const Plan& plan = ev.plan();
  const int m = plan.steps;
  std::vector<Point> pts;
  for (int k = 1; k <= m; ++k) {
    Point x;
    for (const auto& p : plan.params) x.push_back(p.lower + (k - 1) * (p.upper - p.lower) / (m - 1));  // eqs 20-21
    pts.push_back(x);
  }
  const auto res = ev.evaluate(pts);
  std::vector<analysis::ClimbRow> rows;
  json steps = json::array();
  for (int k = 0; k < m; ++k) {
    rows.push_back({static_cast<double>(k + 1), res[k].x, {res[k].r_c, res[k].r_l}});
    json s = eval_json(plan, res[k]);
    s["step"] = k + 1;
    steps.push_back(s);
  }
  const auto degree = plan.fit == "cubic" ? analysis::FitDegree::cubic : analysis::FitDegree::quadratic;
  const auto climb = analysis::analyse_climb(rows, {"R_C", "R_L"}, degree, plan.source.string());
  json fits = json::object();
  for (const auto& f : climb.fits)
    fits[f.name] = {{"quadratic", fit_json(f.quadratic, f.quadratic_optimum)}, {"cubic", fit_json(f.cubic, f.cubic_optimum)}};
  MethodResult r;
  r.result = {{"steps", steps}, {"fit_used", plan.fit}, {"fits", fits}};
  r.optimum_step = climb.optimum_step;
  r.optimum = ev.evaluate_one(climb.optimum_params);  // eq 22 at the optimum step, simulated
  r.simulations_method = ev.simulations();
  r.sensitivity = sensitivity_at(ev, r.optimum->x, *r.optimum);
  return r;
}

namespace {

/// The evaluation of highest index so far (the first of equals); the evaluator holds at least one.
const Evaluation& best_evaluation(const Evaluator& ev) {
  const Evaluation* best = &ev.all().front();
  for (const auto& e : ev.all())
    if (e.index > best->index) best = &e;
  return *best;
}

/// The index at unit coordinates `u` (each mapped onto its parameter's range, clamped to it).
double index_at(Evaluator& ev, const std::vector<double>& u) {
  const Plan& plan = ev.plan();
  Point x(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) {
    const auto& p = plan.params[i];
    x[i] = p.lower + std::clamp(u[i], 0.0, 1.0) * (p.upper - p.lower);
  }
  return ev.evaluate_one(x).index;
}

}  // namespace

MethodResult run_bobyqa(Evaluator& ev) {
  const Plan& plan = ev.plan();
  const std::size_t n = plan.params.size();
  support::BobyqaSettings s;
  s.lower.assign(n, 0.0);
  s.upper.assign(n, 1.0);
  s.initial_step.assign(n, plan.initial_step);
  // Stop on the step size only: near its maximum a Pearson index is flat to second order (1 - r grows as
  // the square of the parameter error), so an index tolerance would stop the search far from the optimum.
  s.xtol_abs = 1e-4;  // a ten-thousandth of each range
  s.max_evaluations = plan.max_evaluations;
  s.maximise = true;
  // NLopt's BOBYQA needs two or more variables; one parameter is a line search (COBYLA).
  s.cobyla_for_one = true;
  std::vector<double> u;
  for (const auto& p : plan.params) u.push_back((p.start - p.lower) / (p.upper - p.lower));
  std::vector<double> calls;  // index of each call, in order
  const auto run = support::bobyqa(
      [&](const std::vector<double>& x) {
        const double v = index_at(ev, x);
        calls.push_back(v);
        return v;
      },
      std::move(u), s);
  if (run.stop != support::BobyqaStop::roundoff_limited && static_cast<int>(run.stop) < 0)
    throw StageError("calibrate", "NLopt failed: " + run.stop_text);
  // The best point the optimizer saw (its own report; re-read from the evaluations for every score).
  MethodResult r;
  r.optimum = best_evaluation(ev);
  double best_so_far = -1e300;
  json trace = json::array();
  for (std::size_t k = 0; k < calls.size(); ++k) {
    best_so_far = std::max(best_so_far, calls[k]);
    trace.push_back({{"call", k + 1}, {"index", calls[k]}, {"best", best_so_far}});
  }
  r.result = {{"algorithm", run.algorithm},
              {"stop", run.stop_text},
              {"calls", calls.size()},
              {"max_evaluations", plan.max_evaluations},
              {"initial_step", plan.initial_step},
              {"trace", trace}};
  r.simulations_method = ev.simulations();
  // The identifiability check's probes are simulations like the optimizer's own. One that scores above
  // the optimum becomes the optimum, and the check is made again around it (twice at most), so the
  // result is never worse than a point the run evaluated. On a DEM pull this happens: the index is rough
  // at the 1e-3 level (a chaotic system, so nearby parameters give curves that differ beyond their
  // trend), and a probe a tenth of a range away can beat the optimizer's last point.
  constexpr int kMaxRecentre = 2;
  int recentred = 0;
  for (;;) {
    r.sensitivity = sensitivity_at(ev, r.optimum->x, *r.optimum);
    const Evaluation& top = best_evaluation(ev);
    if (top.index <= r.optimum->index) break;
    r.optimum = top;
    if (++recentred > kMaxRecentre) {
      r.result["sensitivity_one_step_away"] = true;  // measured around the point before the last probe
      break;
    }
  }
  r.result["recentred_on_probe"] = recentred;
  return r;
}

MethodResult run_method(Evaluator& ev) {
  switch (ev.plan().method) {
    case Method::single_factor: return run_single_factor(ev);
    case Method::plackett_burman: return run_plackett_burman(ev);
    case Method::steepest_ascent: return run_steepest_ascent(ev);
    case Method::bobyqa: return run_bobyqa(ev);
  }
  throw std::logic_error("calibrate: unknown method");
}

json result_json(const Evaluator& ev, const MethodResult& r) {
  const Plan& plan = ev.plan();
  json params = json::array();
  for (const auto& p : plan.params)
    params.push_back({{"name", p.name}, {"unit", p.unit}, {"lower", p.lower}, {"upper", p.upper}, {"fixed", p.fixed},
                      {"start", p.start}});
  json conditions = json::array();
  for (const auto& c : plan.conditions) conditions.push_back(c.label(true));
  json ident = json::array();
  for (const auto& s : r.sensitivity)
    ident.push_back({{"name", s.name}, {"delta_index", s.delta_index}, {"identifiable", s.identifiable}});
  json out = {{"plan", plan.source.string()},
              {"method", method_name(plan.method)},
              {"index", {{"kind", index_name(plan.index.kind)},
                         {"weight_pearson", plan.index.weight_pearson},
                         {"weight_nrmse", plan.index.weight_nrmse}}},
              {"config", plan.quick ? "quick" : "paper"},
              {"conditions", conditions},
              {"parameters", params},
              {"evaluations", ev.all().size()},
              {"simulations", ev.simulations()},
              {"simulations_method", r.simulations_method},
              {"flat_threshold", plan.flat_threshold},
              {"identifiability", ident},
              {"result", r.result}};
  if (r.optimum) {
    json o = eval_json(plan, *r.optimum);
    o["point"] = o["params"];
    json unidentified = json::array();
    for (const auto& s : r.sensitivity)
      if (!s.identifiable) {
        o["params"][s.name] = nullptr;  // not given a value the curves cannot support
        unidentified.push_back(s.name);
      }
    o["unidentified"] = unidentified;
    if (r.optimum_step) o["step"] = *r.optimum_step;
    out["optimum"] = o;
  }
  return out;
}

std::string evaluations_csv(const Evaluator& ev) {
  const Plan& plan = ev.plan();
  std::ostringstream s;
  s << "run";
  for (const auto& p : plan.params) s << "," << p.name;
  s << ",F_C,R_C,F_L,R_L,NRMSE_C,NRMSE_L,index\n";
  auto num = [](double v) { return support::format_number("%.9g", v); };
  std::size_t k = 0;
  for (const auto& e : ev.all()) {
    s << ++k;
    for (double v : e.x) s << "," << num(v);
    s << "," << num(e.f_c) << "," << num(e.r_c) << "," << num(e.f_l) << "," << num(e.r_l) << "," << num(e.nrmse_c) << ","
      << num(e.nrmse_l) << "," << num(e.index) << "\n";
  }
  return s.str();
}

}  // namespace plantdem::calibration
