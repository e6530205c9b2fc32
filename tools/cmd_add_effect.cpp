// `plantdem add-effect NAME --model PLANT.h5 --measured CSV... [--quick] -o PLANT2.h5 [--json F]`: switch a
// candidate effect on, calibrate its parameters against the bench curves (diagnosis/calibrate: NLopt
// BOBYQA within the effects table's ranges, through pull::simulate), write the new model version with
// the effect carried in it (Model::effects), and append both versions' errors to the ledger beside it
// (diagnosis/ledger; default ledger.json in the new model's folder). Every input is checked before the
// first simulation; the model and the ledger are written only after the calibration has finished.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "diagnosis/calibrate.hpp"
#include "diagnosis/inputs.hpp"
#include "diagnosis/ledger.hpp"
#include "diagnosis/simulator.hpp"
#include "effects/effect_table.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/commands.hpp"
#include "tools/sim_options.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string effect, model, output, json_path, ledger;
  std::vector<std::string> measured, params, start;
  SimFlags sim;
  int max_evaluations = 40;
};

std::string f(const char* fm, double v) { return support::format_number(fm, v); }

std::string command_line(const Args& a) {
  std::string s = "plantdem add-effect " + a.effect + " --model " + a.model + " --measured";
  for (const auto& m : a.measured) s += " " + m;
  if (a.sim.quick) s += " --quick";
  return s + " -o " + a.output;
}

diagnosis::LedgerEntry entry_of(const std::string& model, const std::vector<EffectSetting>& effects,
                                const diagnosis::ErrorSummary& e, const std::vector<analysis::PullCondition>& conds,
                                const Args& a) {
  diagnosis::LedgerEntry l;
  l.model = model;
  std::error_code ec;
  if (fs::is_regular_file(model, ec)) l.model_sha256 = io::sha256_file(model);
  l.effects = effects;
  l.rmse = e.rmse;
  l.noise = e.noise;
  for (std::size_t i = 0; i < conds.size(); ++i)
    l.conditions.push_back({e.labels[i], conds[i].pull_speed, e.rmse_by_condition[i], e.noise_by_condition[i]});
  l.measured = a.measured;
  l.date = diagnosis::utc_now();
  l.command = command_line(a);
  return l;
}

/// The ledger: --ledger, or ledger.json beside the new model.
fs::path ledger_path(const Args& a) {
  return a.ledger.empty() ? fs::path(a.output).parent_path() / "ledger.json" : fs::path(a.ledger);
}

/// The effects named: "viscous_drag", or two at once as diagnose names them ("a+b") or as a list ("a,b").
std::vector<std::string> effect_names(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = text.find_first_of(",+", start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  for (const auto& n : out) {
    if (n.empty()) throw InputError("add-effect NAME", "'" + text + "' has an empty effect name", "write e.g. viscous_drag or viscous_drag+root_anchorage");
    if (n.rfind("param:", 0) == 0)
      throw InputError("add-effect NAME", "'" + n + "' is a model parameter, not an effect",
                       "calibrate a parameter with plantdem calibrate; add-effect adds effects");
    effects::find_effect(n, "add-effect NAME");
  }
  return out;
}

/// The optimiser's options: --params, --start PARAM=VALUE (checked against the effects' table entries by
/// the calibration) and --max-evaluations.
diagnosis::CalibrationOptions calibration_options(const Args& a) {
  diagnosis::CalibrationOptions opt;
  opt.params = a.params;
  opt.max_evaluations = a.max_evaluations;
  for (const auto& s : a.start) {
    const auto eq = s.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0.0 : std::strtod(s.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || end == s.c_str() + eq + 1 || *end != '\0')
      throw InputError("--start", "'" + s + "' is not PARAM=VALUE", "write e.g. coefficient=40");
    opt.start[s.substr(0, eq)] = v;
  }
  opt.progress = [](const std::string& s) { std::cerr << "add-effect: " << s << "\n"; };
  return opt;
}

/// The new version: the parent with the calibrated effect, its provenance pointing at the parent.
Model new_version(const Args& a, const Model& plant, const diagnosis::CalibrationResult& r) {
  Model out = plant;
  for (const auto& st : r.settings) out.effects.push_back(st);
  out.provenance.parameters["parent.source_file"] = plant.provenance.source_file;
  out.provenance.parameters["parent.command"] = plant.provenance.command;
  out.provenance.source_file = a.model;
  out.provenance.source_sha256 = io::sha256_file(a.model);
  out.provenance.command = "add-effect " + a.effect;
  out.provenance.plantdem_version = kVersion;
  out.provenance.created_utc = diagnosis::utc_now();
  for (const auto& st : r.settings)
    for (const auto& p : effects::find_effect(st.name).params)
      out.provenance.parameters[st.name + "." + std::string(p.name) + " [" + std::string(p.unit) + "]"] =
          support::exact(st.params.at(std::string(p.name)));
  return out;
}

void print_result(const Args& a, const diagnosis::CalibrationResult& r,
                  const std::vector<analysis::PullCondition>& conds, const fs::path& ledger,
                  std::size_t versions) {
  std::cout << "add-effect " << a.effect << ": RMSE " << f("%.4g", r.before.rmse) << " N -> "
            << f("%.4g", r.after.rmse) << " N ("
            << f("%+.1f", r.before.rmse > 0 ? 100 * (r.after.rmse / r.before.rmse - 1) : 0.0) << " %), noise "
            << f("%.3g", r.after.noise) << " N, " << r.evaluations << " evaluations (" << r.stop_reason
            << ")\n";
  for (const auto& [k, v] : r.params)
    std::cout << "  " << (r.settings.size() > 1 ? "" : a.effect + ".") << k << " = " << support::num(v) << "\n";
  for (std::size_t i = 0; i < conds.size(); ++i)
    std::cout << "  " << r.before.labels[i] << ": " << f("%.4g", r.before.rmse_by_condition[i]) << " N -> "
              << f("%.4g", r.after.rmse_by_condition[i]) << " N\n";
  std::cout << "model: " << a.output << "\nledger: " << ledger.string() << " (" << versions << " versions)\n";
}

json effects_of(const diagnosis::CalibrationResult& r) {
  json e = json::array();
  for (const auto& st : r.settings) e.push_back(st.name);
  return e;
}

/// Every parameter as written: of the effect, or by effect when several were added.
json effect_params(const diagnosis::CalibrationResult& r) {
  if (r.settings.size() == 1) return r.settings.front().params;
  json j = json::object();
  for (const auto& st : r.settings) j[st.name] = st.params;
  return j;
}

json result_json(const Args& a, const diagnosis::CalibrationResult& r,
                 const std::vector<analysis::PullCondition>& conds, const fs::path& ledger, double wall) {
  json by = json::array();
  for (std::size_t i = 0; i < conds.size(); ++i)
    by.push_back({{"condition", r.before.labels[i]},
                  {"pull_speed_m_s", conds[i].pull_speed},
                  {"rmse_before", r.before.rmse_by_condition[i]},
                  {"rmse_after", r.after.rmse_by_condition[i]},
                  {"noise", r.after.noise_by_condition[i]}});
  return {{"effect", a.effect},
          {"rmse_before", r.before.rmse},
          {"rmse_after", r.after.rmse},
          {"noise", r.after.noise},
          {"params", r.params},
          {"effects", effects_of(r)},
          {"effect_params", effect_params(r)},
          {"conditions", by},
          {"evaluations", r.evaluations},
          {"stop_reason", r.stop_reason},
          {"model", a.output},
          {"parent", a.model},
          {"ledger", ledger.string()},
          {"configuration", a.sim.quick ? "quick" : "paper"},
          {"wall_s", wall},
          {"units", "SI: RMSE in N over all measured curves and channels"}};
}

void run(const Args& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> names = effect_names(a.effect);
  // The ledger is appended to, so it is read and written by design; the new model and the JSON must be
  // neither it, the model nor a measured file, and every output must be writable, before any pull.
  const fs::path ledger = ledger_path(a);
  std::vector<NamedPath> inputs = {{"--model", a.model}};
  for (const auto& m : a.measured) inputs.push_back({"--measured", m});
  check_outputs(inputs, {{"-o", a.output}, {"--json", a.json_path},
                         {a.ledger.empty() ? "the ledger (default, beside -o)" : "--ledger", ledger}});
  const auto measured = diagnosis::load_measured(a.measured);
  const Model plant = io::read_model(a.model);
  pull::Variant base;
  base.effects = plant.effects;
  const diagnosis::CalibrationOptions opt = calibration_options(a);
  const auto sim = diagnosis::make_simulator(plant, a.model, pull::PullSpec{}, sim_options(a.sim));
  const auto r = diagnosis::calibrate_effects(measured, base, names, sim, opt);

  const Model out = new_version(a, plant, r);
  io::write_model(a.output, out);

  const auto conds = diagnosis::conditions_of(measured);
  auto parent = entry_of(a.model, plant.effects, r.before, conds, a);
  auto child = entry_of(a.output, out.effects, r.after, conds, a);
  parent.command = "(parent of) " + parent.command;
  child.parent = a.model;
  child.added_effect = a.effect;
  const auto written = diagnosis::append_to_ledger(ledger, {parent, child});

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_result(a, r, conds, ledger, written.entries.size());
  if (!a.json_path.empty())
    write_text_atomically(a.json_path, result_json(a, r, conds, ledger, wall).dump(2) + "\n");
}

}  // namespace

void register_add_effect(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "add-effect", "Switch an effect on, calibrate it against bench curves, write the new model and its ledger entry");
  c->add_option("name", args->effect,
                "Effect to add (plantdem effects lists them); two at once as a+b or a,b (as diagnose names them)")
      ->required();
  c->add_option("--model", args->model, "Plant model (HDF5) the effect is added to")->required()->check(CLI::ExistingFile);
  c->add_option("--measured", args->measured, "Measured bench CSVs (time_s, F_L_N, ...; conditions in the header)")
      ->required();
  c->add_option("-o,--output", args->output, "The new model version (HDF5)")->required();
  add_quick_flag(*c, args->sim, kQuickFitHelp);
  c->add_option("--params", args->params, "Effect parameters to calibrate (default: the effect's main ones)")
      ->delimiter(',');
  c->add_option("--start", args->start, "Start value of a parameter, PARAM=VALUE (repeatable)");
  c->add_option("--max-evaluations", args->max_evaluations, "Simulation rounds the optimiser may use");
  c->add_option("--ledger", args->ledger, "Ledger file (default: ledger.json beside the new model)");
  add_cache_option(*c, args->sim, kCacheFitHelp);
  add_bed_cache_option(*c, args->sim, kBedCacheFitHelp);
  add_threads_option(*c, args->sim, kThreadsFitHelp);
  c->add_option("--json", args->json_path, "Write rmse_before, rmse_after and the calibrated params as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
