// `plantdem compare RUN_DIR... --measured CSV... [--report DIR] [--json F]`: simulated pull runs
// against measured bench curves. Every input is read and checked, and every measured curve
// paired with its run, before anything is written: bad input leaves no report and no JSON behind.
// The comparison itself is analysis/compare; this file is the command line, the console summary and
// the JSON; analysis/report_html draws the HTML report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "analysis/compare.hpp"
#include "analysis/report_html.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::vector<std::string> runs, measured;
  std::string report, json_path;
  double max_shift = 0.5;
  bool max_shift_given = false;
};

const char* mode_name(analysis::ClampMode m) {
  return m == analysis::ClampMode::fixed_force ? "fixed_force" : "until_no_slip";
}

json condition_json(const analysis::PullCondition& c) {
  json j = {{"pull_speed_m_s", c.pull_speed}, {"clamp_mode", mode_name(c.clamp_mode)}};
  if (c.clamp_mode == analysis::ClampMode::fixed_force) j["clamp_force_N"] = c.clamp_force;
  return j;
}

json phase_errors_json(const std::vector<analysis::PhaseError>& v) {
  json a = json::array();
  for (const auto& e : v)
    a.push_back({{"phase", analysis::phase_name(e.phase)},
                 {"t_begin_s", e.t_begin},
                 {"t_end_s", e.t_end},
                 {"samples", e.samples},
                 {"rmse", e.rmse},
                 {"bias", e.bias},
                 {"relative_bias", e.relative_bias},
                 {"peak_measured", e.peak_measured},
                 {"peak_simulated", e.peak_simulated},
                 {"peak_error", e.peak_error}});
  return a;
}

json failure_json(const analysis::CompareResult& r, const analysis::Failure& f) {
  return {{"text", f.text},
          {"condition", r.conditions[f.condition].label},
          {"pull_speed_m_s", r.conditions[f.condition].condition.pull_speed},
          {"channel", f.quantity},
          {"phase", analysis::phase_name(f.phase)},
          {"t_begin_s", f.t_begin},
          {"t_end_s", f.t_end},
          {"measure", f.measure},
          {"error", f.error},
          {"sign", f.error < 0 ? -1 : 1},
          {"rmse", f.rmse},
          {"score", f.score},
          {"beyond_noise", f.beyond_noise}};
}

json result_json(const analysis::CompareResult& r, const Args& a) {
  json conds = json::array();
  for (const auto& c : r.conditions) {
    json j = condition_json(c.condition);
    j["label"] = c.label;
    j["simulated"] = c.simulated_source;
    json measured = json::array();
    for (auto k : c.curves) measured.push_back(r.curves[k].measured_source);
    j["measured"] = measured;
    json chans = json::object();
    for (const auto& s : c.channels) {
      chans[s.quantity] = {{"curves", s.curves},
                           {"pearson_r", s.pearson_r},
                           {"rmse", s.rmse},
                           {"nrmse", s.nrmse},
                           {"peak_error", s.peak_error},
                           {"impulse_error", s.impulse_error},
                           {"t_peak_measured_s", s.t_peak_measured},
                           {"t_peak_simulated_s", s.t_peak_simulated},
                           {"noise", s.noise},
                           {"phases", phase_errors_json(s.phases)}};
      // The paper's names for the two correlation indices (eqs 18-19).
      if (s.quantity == "F_L") j["R_L"] = s.pearson_r;
      if (s.quantity == "F_C") j["R_C"] = s.pearson_r;
    }
    j["channels"] = chans;
    conds.push_back(j);
  }
  json curves = json::array();
  for (const auto& cv : r.curves) {
    json phases = json::object();
    for (const auto& w : cv.phases.windows)
      phases[analysis::phase_name(w.phase)] = {{"found", w.found}, {"t_begin_s", w.t_begin}, {"t_end_s", w.t_end}};
    json chans = json::object();
    for (const auto& ch : cv.channels) {
      const auto& m = ch.metrics;
      chans[ch.quantity] = {{"pearson_r", m.pearson_r},
                            {"rmse", m.rmse},
                            {"nrmse", m.nrmse},
                            {"peak_measured", m.peak_measured},
                            {"peak_simulated", m.peak_simulated},
                            {"peak_error", m.peak_error},
                            {"t_peak_measured_s", m.t_peak_measured},
                            {"t_peak_simulated_s", m.t_peak_simulated},
                            {"impulse_measured", m.impulse_measured},
                            {"impulse_simulated", m.impulse_simulated},
                            {"impulse_error", m.impulse_error},
                            {"offset", m.offset},
                            {"samples", m.samples},
                            {"noise", ch.noise},
                            {"phases", phase_errors_json(ch.phases)}};
    }
    json j = {{"measured", cv.measured_source},
              {"simulated", cv.simulated_source},
              {"condition", condition_json(cv.condition)},
              {"shift_s", cv.shift},
              {"slip_rule", cv.phases.slip_rule},
              {"phases", phases},
              {"channels", chans}};
    if (const auto* l = cv.channel("F_L")) j["R_L"] = l->metrics.pearson_r;
    if (const auto* c = cv.channel("F_C")) j["R_C"] = c->metrics.pearson_r;
    curves.push_back(j);
  }
  json failures = json::array();
  for (const auto& f : r.failures) failures.push_back(failure_json(r, f));
  return {{"verdict", r.verdict},
          {"worst", r.failures.empty() ? json(nullptr) : failure_json(r, r.failures.front())},
          {"failures", failures},
          {"conditions", conds},
          {"curves", curves},
          {"unused_runs", r.unused_runs},
          {"time_base", "simulated run clock (measured time - shift_s)"},
          {"units", "SI: N, s; relative errors as fractions, signed simulated - measured"},
          {"report", a.report.empty() ? json(nullptr) : json(a.report)}};
}

std::string f3(double v, const char* f = "%.3f") { return support::format_number(f, v); }

void print_summary(const analysis::CompareResult& r) {
  std::cout << "compared " << r.curves.size() << " measured curve(s) in " << r.conditions.size()
            << " condition(s); times in the simulated runs' clock\n";
  std::cout << "  condition                 n   R_L     R_C     RMSE_L(N)  NRMSE_L  peak_L    impulse_L\n";
  for (const auto& c : r.conditions) {
    const auto* l = c.channel("F_L");
    const auto* k = c.channel("F_C");
    char line[256];
    std::snprintf(line, sizeof line, "  %-24s %2zu  %6s  %6s  %9s  %6s %%  %+6.1f %%  %+6.1f %%\n", c.label.c_str(),
                  c.curves.size(), l ? f3(l->pearson_r).c_str() : "-", k ? f3(k->pearson_r).c_str() : "-",
                  l ? f3(l->rmse, "%.3g").c_str() : "-", l ? f3(100 * l->nrmse, "%.1f").c_str() : "-",
                  l ? 100 * l->peak_error : 0.0, l ? 100 * l->impulse_error : 0.0);
    std::cout << line;
  }
  std::cout << "where it fails: " << r.verdict << "\n";
  for (std::size_t i = 1; i < std::min<std::size_t>(4, r.failures.size()); ++i)
    if (r.failures[i].beyond_noise) std::cout << "  then: " << r.failures[i].text << "\n";
  for (const auto& u : r.unused_runs) std::cout << "note: no measured curve for run " << u << "\n";
}

fs::path sensors_file(const std::string& run) {
  std::error_code ec;
  const fs::path p(run);
  if (fs::is_directory(p, ec)) {
    if (!fs::is_regular_file(p / "sensors.csv", ec))
      throw InputError(run, "run folder has no sensors.csv",
                       "pass a folder written by the pull simulation (it holds sensors.csv)");
    return p / "sensors.csv";
  }
  if (fs::is_regular_file(p, ec)) return p;
  throw InputError(run, "run folder not found", "check the path (a run folder holds sensors.csv)");
}

/// A given --max-shift beyond the longest curve's duration searches shifts at which the curves no
/// longer overlap (and a huge one takes hours): refused, with the duration in the message.
void check_max_shift(const Args& a, const std::vector<const analysis::Recording*>& all) {
  if (!a.max_shift_given) return;
  double longest = 0.0;
  for (const auto* r : all)
    if (!r->t.empty()) longest = std::max(longest, r->t.back() - r->t.front());
  if (a.max_shift > longest)
    throw InputError("--max-shift",
                     "is " + support::format_number("%g", a.max_shift) + " s, longer than the longest curve (" +
                         support::format_number("%.4g", longest) + " s); allowed range [0, " +
                         support::format_number("%.4g", longest) + "] s (beyond it the curves no longer overlap)",
                     "give a shift up to the curves' duration, e.g. --max-shift " +
                         support::format_number("%.2g", std::min(0.5, longest)));
}

void run(const Args& a) {
  if (!(a.max_shift >= 0.0) || !std::isfinite(a.max_shift))
    throw InputError("--max-shift", "is " + support::format_number("%g", a.max_shift) + " s; it must be 0 or positive",
                     "give a time in s, e.g. 0.5 (0: no alignment)");

  // No output may be an input: the report folder is written anew as a whole, so it must hold none of
  // the runs or measured files, and --json must be none of them.
  std::vector<NamedPath> inputs;
  for (const auto& r : a.runs) {
    inputs.push_back({"RUN_DIR", r});
    inputs.push_back({"RUN_DIR (its sensors.csv)", fs::path(r) / "sensors.csv"});
  }
  for (const auto& m : a.measured) inputs.push_back({"--measured", m});
  check_outputs(inputs, {{"--json", a.json_path}}, {{"--report", a.report}});
  check_inputs_outside(inputs, {"--report", a.report});
  // Refuse early: a missing plotting tool should not cost a whole comparison first.
  fs::path gnuplot;
  if (!a.report.empty()) gnuplot = analysis::find_gnuplot();

  std::vector<analysis::Recording> sims, meas;
  for (const auto& r : a.runs) sims.push_back(analysis::load_recording(sensors_file(r), "simulated"));
  for (const auto& m : a.measured) meas.push_back(analysis::load_recording(m, "measured"));
  std::vector<const analysis::Recording*> all;
  for (const auto& r : meas) all.push_back(&r);
  for (const auto& r : sims) all.push_back(&r);
  analysis::check_consistent_units(all);
  check_max_shift(a, all);

  analysis::CompareOptions opt;
  opt.align.max_shift = a.max_shift;
  const auto result = analysis::compare_recordings(meas, sims, opt);
  print_summary(result);
  if (!a.report.empty()) {
    analysis::write_compare_report(a.report, result, analysis::ReportInputs{a.runs, a.measured}, gnuplot);
    std::cout << "report: " << (fs::path(a.report) / "index.html").string() << "\n";
  }
  if (!a.json_path.empty()) write_text_atomically(a.json_path, result_json(result, a).dump(2) + "\n");
}

}  // namespace

void register_compare(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "compare", "Compare simulated pull runs with measured bench curves: metrics, phases, where it fails");
  c->add_option("runs", args->runs, "Run folders of the pull simulation (each holds sensors.csv), one per condition")
      ->required();
  c->add_option("--measured", args->measured,
                "Measured bench CSVs (time_s, F_L_N, F_C_N, ...; '# pull_speed_m_s = 0.3' etc. in the header)")
      ->required();
  c->add_option("--report", args->report, "Write an HTML report with plots (gnuplot) to this folder");
  c->add_option("--json", args->json_path, "Write the comparison as JSON");
  c->add_option("--max-shift", args->max_shift,
                "Largest start-of-pull time shift searched either way (s, default 0.5; at most the curves' duration)");
  c->callback([args, c] {
    args->max_shift_given = c->count("--max-shift") > 0;
    run(*args);
  });
}

}  // namespace plantdem::tools
