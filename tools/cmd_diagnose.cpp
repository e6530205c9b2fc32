// `plantdem diagnose --model PLANT.h5 --measured CSV... [--quick] [--effects a,b,...] [--json F]`: which
// candidate effect, or which model parameter, explains the residual between the bench curves and the
// model, or that none does. Every input is read and checked before the first simulation; the
// simulations (base + one probe per candidate, at every measured condition) run as one batch of
// pull::simulate and are cached, so a second diagnosis, or add-effect after it, reuses them.
// The analysis is diagnosis/diagnose; this file is the command line, the console summary and the JSON.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/inputs.hpp"
#include "diagnosis/simulator.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/commands.hpp"
#include "tools/sim_options.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string model, json_path;
  std::vector<std::string> measured, effects, params, probes;
  SimFlags sim;
  bool no_params = false;
  int spread_beds = 3;
  int confirm = 6;
};

std::string f(const char* fm, double v) { return support::format_number(fm, v); }

json residual_json(const diagnosis::ResidualDescription& d) {
  json speeds = json::array();
  for (const auto& s : d.by_speed)
    speeds.push_back({{"pull_speed_m_s", s.speed}, {"curves", s.curves}, {"bias_N", s.bias}, {"rms_N", s.rms},
                      {"relative_rms", s.relative_rms}, {"noise_N", s.noise}});
  auto bins = [](const std::vector<diagnosis::BinRow>& v, const char* lo, const char* hi) {
    json a = json::array();
    for (const auto& b : v)
      a.push_back({{"label", b.label}, {lo, b.lo}, {hi, b.hi}, {"samples", b.samples}, {"bias_N", b.bias}, {"rms_N", b.rms}});
    return a;
  };
  json peaks = json::array();
  for (const auto& p : d.peaks) peaks.push_back({{"frequency_Hz", p.frequency}, {"power_fraction", p.power_fraction}});
  return {{"channel", "F_L"},
          {"rms_N", d.rms},
          {"noise_N", d.noise},
          {"by_speed", speeds},
          {"speed_slope_N_per_m_s", d.speed_slope},
          {"speed_correlation", d.speed_correlation},
          {"by_phase", bins(d.by_phase, "t_begin_s", "t_end_s")},
          {"by_displacement", bins(d.by_displacement, "rise_begin_m", "rise_end_m")},
          {"force_slope", d.force_slope},
          {"force_correlation", d.force_correlation},
          {"spectrum", {{"peaks", peaks},
                        {"below_5_Hz", d.low_fraction},
                        {"5_to_50_Hz", d.mid_fraction},
                        {"above_50_Hz", d.high_fraction}}},
          {"text", d.text}};
}

json run_json(const diagnosis::ConfirmedRun& r) {
  return {{"amplitude", r.amplitude}, {"estimate", r.estimate}, {"rms_over_floor", r.rms_ratio}, {"rss", r.rss},
          {"band_over_floor", r.band_ratio}, {"band_Hz", r.band_hz}, {"within_floor", r.within_floor},
          {"floor_N", r.floor_N}, {"realisations", r.realisations}};
}

json spread_json(const diagnosis::ModelSpread& s) {
  json conds = json::array();
  for (const auto& c : s.conditions) {
    json chans = json::array();
    for (const auto& ch : c.channels) {
      json phases = json::array();
      for (const auto& p : ch.phases)
        if (p.found)
          phases.push_back({{"phase", analysis::phase_name(p.phase)}, {"t_begin_s", p.t_begin}, {"t_end_s", p.t_end},
                            {"spread_N", p.spread}, {"pair_samples", p.samples}});
      chans.push_back({{"quantity", ch.quantity}, {"overall_N", ch.overall}, {"by_phase", phases}});
    }
    conds.push_back({{"condition", c.condition.label(true)}, {"channels", chans}});
  }
  return {{"bed_seeds", s.seeds}, {"conditions", conds}};
}

json confirmation_json(const diagnosis::Confirmation& c) {
  json cands = json::array();
  for (const auto& k : c.candidates) {
    json runs = json::array();
    for (const auto& r : k.runs) runs.push_back(run_json(r));
    cands.push_back({{"effect", k.name},
                     {"kind", k.kind == diagnosis::CandidateKind::effect ? "effect" : "param"},
                     {"estimate_param", k.estimate_param},
                     {"unit", k.unit},
                     {"within_floor", k.within_floor},
                     {"estimate_range", {k.estimate_low, k.estimate_high}},
                     {"best", run_json(k.best_run())},
                     {"runs", runs}});
  }
  json pairs = json::array();
  for (const auto& p : c.pairs)
    pairs.push_back({{"first", p.first}, {"second", p.second}, {"first_run", run_json(p.first_run)},
                     {"second_run", run_json(p.second_run)}, {"rms_over_floor", p.first_run.rms_ratio},
                     {"within_floor", p.within_floor}});
  return {{"candidates", cands}, {"pairs", pairs}, {"simulations", c.simulations}, {"failed_pulls", c.failures}};
}

json diagnosis_json(const diagnosis::Diagnosis& d, const Args& a, double wall) {
  json ranking = json::array();
  for (const auto& e : d.explanation.ranking) {
    json j = {{"effect", e.name},
              {"kind", e.kind == diagnosis::CandidateKind::effect ? "effect" : "param"},
              {"explained_fraction", e.explained_fraction},
              {"score", e.score},
              {"delta_bic", e.score},
              {"delta_aic", e.delta_aic},
              {"delta_chi2", e.delta_chi2},
              {"fitted_parameters", e.fitted_parameters},
              {"beats_noise", e.beats_noise},
              {"amplitude", e.amplitude},
              {"amplitude_sd", e.amplitude_sd},
              {"explained_by_curve", e.explained_by_curve}};
    if (!e.estimate_param.empty())
      j["estimate"] = {{"param", e.estimate_param}, {"value", e.estimate}, {"unit", e.unit},
                       {"probe", e.probe_value}, {"null", e.null_value}};
    else
      j["estimate"] = nullptr;
    ranking.push_back(j);
  }
  json sel = json::array();
  for (const auto& s : d.explanation.selection)
    sel.push_back({{"effect", s.name}, {"coefficient", s.coefficient},
                   {"explained_fraction", s.explained_fraction}, {"score", s.score}});
  json conds = json::array();
  for (const auto& c : d.conditions) conds.push_back(c.label(true));
  json curves = json::array();
  for (const auto& c : d.curves) curves.push_back({{"measured", c.source}, {"condition", c.condition.label(true)}, {"shift_s", c.shift}});
  return {{"verdict", d.explanation.verdict},
          {"reason", d.explanation.reason},
          {"verdict_effects", d.confirmation.verdict_effects},
          {"best_partial", d.confirmation.best_partial},
          {"screening_verdict", d.screening_verdict},
          {"floor_N", d.confirmation.floor_N},
          {"verdict_floor_N", d.confirmation.verdict_floor_N},
          {"noise_N", d.confirmation.noise_N},
          {"base_rms_N", d.confirmation.base_rms_N},
          {"base_rms_over_floor", d.confirmation.base_rms_ratio},
          {"base_band_over_floor", d.confirmation.base_band_ratio},
          {"base_band_Hz", d.confirmation.base_band_hz},
          {"band_ratio", diagnosis::ConfirmOptions{}.band_ratio},
          {"floor_ratio", diagnosis::ConfirmOptions{}.floor_ratio},
          {"spread", spread_json(d.spread)},
          {"confirmed", confirmation_json(d.confirmation)},
          {"ranking", ranking},
          {"selection", sel},
          {"residual", residual_json(d.residual)},
          {"residual_after", residual_json(d.residual_after)},
          {"residual_after_model", d.residual_after_model},
          {"samples", d.explanation.samples},
          {"residual_chi2_per_sample", d.explanation.residual_chi2_per_sample},
          {"conditions", conds},
          {"curves", curves},
          {"model", a.model},
          {"configuration", a.sim.quick ? "quick" : "paper"},
          {"simulations", d.simulations},
          {"wall_s", wall},
          {"score", "screening: delta BIC against no change, floor-whitened: (RSS0 - RSS)/floor^2 - k ln n"}};
}

void print(const diagnosis::Diagnosis& d) {
  const auto& ex = d.explanation;
  const auto& cf = d.confirmation;
  std::cout << "verdict: " << ex.verdict << "\n  " << ex.reason << "\n";
  std::cout << "floor " << f("%.2f", cf.floor_N) << " N (noise " << f("%.2f", cf.noise_N) << " N, model spread over "
            << d.spread.seeds.size() << " beds); the model as it is: RMSE " << f("%.2f", cf.base_rms_N) << " N, "
            << f("%.2f", cf.base_rms_ratio) << " x the floor\n";
  if (!cf.candidates.empty()) {
    std::cout << "  confirmed by real runs              RMSE/floor  estimate\n";
    for (const auto& c : cf.candidates) {
      char line[256];
      const auto& b = c.best_run();
      std::snprintf(line, sizeof line, "  %-34s %9.2f   %s%s\n", c.name.c_str(), b.rms_ratio,
                    c.estimate_param.empty() ? "-" : (c.estimate_param + " = " + f("%.4g", b.estimate) + " " + c.unit).c_str(),
                    c.within_floor ? "  (within the floor)" : "");
      std::cout << line;
    }
    for (const auto& p : cf.pairs)
      std::cout << "  " << p.first << " + " << p.second << ": " << f("%.2f", p.first_run.rms_ratio) << " x the floor"
                << (p.within_floor ? " (within)" : "") << "\n";
  }
  std::cout << "  screening (scaled signatures)      explained  delta BIC  estimate\n";
  for (const auto& e : ex.ranking) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-34s %7.1f %%  %9.1f  %s%s\n", e.name.c_str(), 100 * e.explained_fraction,
                  e.score,
                  e.estimate_param.empty() ? "-" : (e.estimate_param + " = " + f("%.4g", e.estimate) + " " + e.unit).c_str(),
                  e.beats_noise ? "" : "  (not beyond noise)");
    std::cout << line;
  }
  if (!ex.selection.empty()) {
    std::cout << "  joint fit (forward selection):";
    for (const auto& s : ex.selection) std::cout << " + " << s.name << " (" << f("%.0f", 100 * s.explained_fraction) << " %)";
    std::cout << "\n";
  }
  std::cout << "the residual (measured - the model as it is):\n";
  for (const auto& t : d.residual.text) std::cout << "  " << t << "\n";
  if (d.residual_after_model != "the model as it is") {
    std::cout << "what is left after " << d.residual_after_model << ":\n";
    for (const auto& t : d.residual_after.text) std::cout << "  " << t << "\n";
  }
}

/// The model parameters as candidates: --params, or every one of model_params() the model has.
std::vector<diagnosis::Candidate> parameter_candidates(const Args& a, const Model& plant,
                                                       const pull::Variant& base) {
  std::vector<pull::ModelParam> params;
  if (a.params.empty())
    params = pull::model_params();
  else
    for (const auto& p : a.params) params.push_back(pull::find_model_param(p, "--params"));
  const pull::BinConfig cfg = bin_config(a.sim.quick);
  std::map<std::string, double> values;
  for (const auto& p : params) {
    try {
      values[p.name] = pull::model_param_value(plant, cfg, p.name);
    } catch (const InputError& e) {
      if (!a.params.empty()) throw;  // named by the user: the model must have it
      std::cerr << "diagnose: not a candidate: " << e.what() << "\n";
    }
  }
  return diagnosis::param_candidates(base, params, values);
}

void run(const Args& a) {
  const auto t0 = std::chrono::steady_clock::now();
  // --json is neither the model nor a measured file, and can be written: before any pull.
  std::vector<NamedPath> inputs = {{"--model", a.model}};
  for (const auto& m : a.measured) inputs.push_back({"--measured", m});
  check_outputs(inputs, {{"--json", a.json_path}});
  const auto measured = diagnosis::load_measured(a.measured);
  const Model plant = io::read_model(a.model);
  const auto probes = diagnosis::parse_effect_assignments(a.probes, "--probe");
  pull::Variant base;
  base.effects = plant.effects;  // the model's own effects: not candidates, and part of every variant
  auto candidates = diagnosis::effect_candidates(base, a.effects, probes, "--effects");
  if (!a.no_params) {
    const auto pc = parameter_candidates(a, plant, base);
    candidates.insert(candidates.end(), pc.begin(), pc.end());
  }
  if (candidates.empty())
    throw InputError("--effects", "no candidate left (the model carries every effect named)",
                     "name effects the model lacks, or drop --no-params");

  const pull::SimOptions so = sim_options(a.sim);
  const auto conds = diagnosis::conditions_of(measured);
  std::cerr << "diagnose: " << candidates.size() << " candidates x " << conds.size()
            << " condition(s) + base = " << (candidates.size() + 1 + static_cast<std::size_t>(a.spread_beds)) * conds.size() << " pulls ("
            << (a.sim.quick ? "quick" : "paper") << " configuration, cache " << so.cache_dir.string()
            << "), the base on " << a.spread_beds << " more bed(s) for its spread, then up to "
            << a.confirm << " candidate(s) confirmed by real runs\n";
  const auto sim = diagnosis::make_simulator(plant, a.model, pull::PullSpec{}, so);
  diagnosis::DiagnoseOptions dopt;
  dopt.spread_seeds.clear();
  for (int k = 0; k < a.spread_beds; ++k) dopt.spread_seeds.push_back(static_cast<std::uint64_t>(k + 2));
  dopt.confirm.enabled = a.confirm > 0;
  dopt.confirm.candidates = static_cast<std::size_t>(std::max(a.confirm, 0));
  const auto d = diagnosis::diagnose(measured, base, candidates, sim, dopt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print(d);
  std::cout << "wall time " << f("%.1f", wall) << " s for " << d.simulations << " pulls (cached ones read back)\n";
  if (!a.json_path.empty()) write_text_atomically(a.json_path, diagnosis_json(d, a, wall).dump(2) + "\n");
}

}  // namespace

void register_diagnose(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "diagnose", "Which missing effect or model parameter explains the residual to bench curves (or none)");
  c->add_option("--model", args->model, "Plant model (HDF5) to diagnose")->required()->check(CLI::ExistingFile);
  c->add_option("--measured", args->measured, "Measured bench CSVs (time_s, F_L_N, ...; conditions in the header)")
      ->required();
  add_quick_flag(*c, args->sim, kQuickFitHelp);
  c->add_option("--effects", args->effects, "Candidate effects (default: every effect the model lacks)")->delimiter(',');
  c->add_option("--params", args->params, "Candidate model parameters (default: all of model_params)")->delimiter(',');
  c->add_flag("--no-params", args->no_params, "Do not consider model parameter changes");
  c->add_option("--probe", args->probes, "Probe value of an effect's signature, EFFECT.PARAM=VALUE (repeatable)");
  c->add_option("--spread-beds", args->spread_beds,
                 "Other bed realisations (seeds 2, 3, ...) the base is pulled on for the model's spread (0: noise only)")
      ->default_val(3)
      ->check(CLI::Range(0, 16));
  c->add_option("--confirm", args->confirm, "Leading candidates re-simulated at their estimates (0: screening only)")
      ->default_val(6)
      ->check(CLI::Range(0, 16));
  add_cache_option(*c, args->sim, kCacheFitHelp);
  add_bed_cache_option(*c, args->sim, kBedCacheFitHelp);
  add_threads_option(*c, args->sim, kThreadsFitHelp);
  c->add_option("--json", args->json_path, "Write the diagnosis as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
