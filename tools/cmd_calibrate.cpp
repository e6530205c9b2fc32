// `plantdem calibrate PLAN.toml [--json F]`: calibration of a plant's contact parameters against bench
// curves by the plan's method (docs/calibration-plan.md), and `plantdem calibrate --evaluations CSV`: the
// steepest-ascent analysis of a climb of evaluations already made (e.g. the paper's Table 5), without
// running a simulation. Columns: step, X1..X5 (SI; X5 as printed), F_C, R_C, F_L, R_L.
//
// Rationale.
// - The whole plan is read and checked before anything runs (calibration/plan.hpp); a recipe is built
//   once into the output folder (only after the plan has passed the checks), and rebuilt when the recipe
//   changes.
// - Under `mpirun -np N` the ranks share every batch (calibration/farm.hpp); rank 0 alone builds, prints
//   and writes, and the results equal a serial run's.
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "analysis/csv_table.hpp"
#include "analysis/steepest_ascent.hpp"
#include "builder/recipe.hpp"
#include "calibration/farm.hpp"
#include "calibration/methods.hpp"
#include "calibration/plan.hpp"
#include "calibration/report.hpp"
#include "calibration/sim_model.hpp"
#include "calibration/surrogate.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/commands.hpp"
#include "tools/plant_job.hpp"
#include "tools/sim_options.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string plan, evaluations, json_path, fit = "quadratic";
  bool fresh = false, quiet = false, no_plots = false;
};

// ---------------------------------------------------------------------------------------------------
// --evaluations: the analysis of a climb already made

const std::vector<std::string> kParams = {"X1", "X2", "X3", "X4", "X5"};
const std::vector<std::string> kIndices = {"R_C", "R_L"};

json fit_json(const analysis::PolyFit& f, double optimum) {
  return {{"coefficients_from_constant", std::vector<double>(f.coeffs.data(), f.coeffs.data() + f.coeffs.size())},
          {"r_squared", f.r_squared},
          {"optimum_step", optimum},
          {"index_at_optimum", f.eval(optimum)}};
}

void run_evaluations(const Args& a) {
  analysis::FitDegree degree;
  if (a.fit == "quadratic") degree = analysis::FitDegree::quadratic;
  else if (a.fit == "cubic") degree = analysis::FitDegree::cubic;
  else throw InputError("--fit", "'" + a.fit + "' is not a fit", "use quadratic or cubic");

  check_outputs({{"--evaluations", a.evaluations}}, {{"--json", a.json_path}});
  const auto table = analysis::read_csv_table(a.evaluations);
  const std::size_t step_col = table.column("step");
  std::vector<std::size_t> pcols, icols;
  for (const auto& p : kParams) pcols.push_back(table.column(p));
  for (const auto& i : kIndices) icols.push_back(table.column(i));
  std::vector<analysis::ClimbRow> rows;
  for (const auto& r : table.rows) {
    analysis::ClimbRow row{r[step_col], {}, {}};
    for (auto c : pcols) row.params.push_back(r[c]);
    for (auto c : icols) row.indices.push_back(r[c]);
    rows.push_back(std::move(row));
  }
  const auto res = analysis::analyse_climb(rows, kIndices, degree, a.evaluations);

  json fits = json::object();
  for (const auto& f : res.fits)
    fits[f.name] = {{"quadratic", fit_json(f.quadratic, f.quadratic_optimum)},
                    {"cubic", fit_json(f.cubic, f.cubic_optimum)}};
  json params = json::object();
  for (std::size_t k = 0; k < kParams.size(); ++k) params[kParams[k]] = res.optimum_params[k];
  json indices = json::object();
  for (std::size_t k = 0; k < kIndices.size(); ++k) indices[kIndices[k]] = res.optimum_indices[k];
  const json out = {{"method", "steepest-ascent"},
                    {"evaluations", a.evaluations},
                    {"steps", rows.size()},
                    {"fit_used", a.fit},
                    {"fits", fits},
                    {"optimum", {{"step", res.optimum_step}, {"params", params}, {"indices", indices}}}};

  std::cout << "steepest ascent over " << rows.size() << " steps (" << a.evaluations << ")\n";
  for (const auto& f : res.fits)
    std::cout << "  " << f.name << ": quadratic peak at step " << f.quadratic_optimum << " (R^2 "
              << f.quadratic.r_squared << "), cubic peak at step " << f.cubic_optimum << " (R^2 "
              << f.cubic.r_squared << ")\n";
  std::cout << "optimum (" << a.fit << " fits, mean step) x = " << res.optimum_step << ":";
  for (std::size_t k = 0; k < kParams.size(); ++k) std::cout << " " << kParams[k] << "=" << res.optimum_params[k];
  std::cout << "\n";
  if (!a.json_path.empty()) write_text_atomically(a.json_path, out.dump(2) + "\n");
}

// ---------------------------------------------------------------------------------------------------
// PLAN.toml: a calibration

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The plant of a recipe plan, built into OUTPUT/model/plant.h5 unless it is there from the same recipe.
fs::path built_plant(const calibration::Plan& plan, const calibration::Farm& farm,
                     const std::function<void(const std::string&)>& say) {
  const fs::path dir = plan.output / "model";
  const fs::path model = dir / "plant.h5", stamp = dir / "recipe.hash";
  const std::string hash = text_hash(slurp(plan.model));
  if (farm.rank() == 0 && !(fs::exists(model) && fs::exists(stamp) && slurp(stamp) == hash)) {
    say("building the plant of " + plan.model.string());
    PlantJob job;
    job.recipe = builder::parse_recipe(plan.model);
    job.output = model;
    job.source_file = plan.model.string();
    job.exports = false;
    fs::create_directories(dir);
    run_plant_job(job, [&](const std::string& l) { say("build: " + l); });
    write_text_atomically(stamp, hash);
  }
  farm.barrier();
  return model;
}

/// The plan's inputs (the plan, its model or recipe with the corm files a recipe reads, the measured
/// curves) are none of its outputs (--json, the output folder and the files the run writes there), and
/// the outputs can be written: checked once the plan has been read, before a plant is built or a
/// simulation runs.
void check_plan_outputs(const calibration::Plan& plan, const Args& a) {
  std::vector<NamedPath> inputs = {{"PLAN", plan.source}, {"the plan's [model]", plan.model}};
  for (const auto& m : plan.measured_files) inputs.push_back({"the plan's [measured] file", m});
  if (plan.model_kind == calibration::ModelKind::recipe)
    for (auto& in : recipe_inputs(builder::parse_recipe(plan.model))) inputs.push_back(std::move(in));
  const NamedPath folder{"the plan's [output] folder", plan.output};
  check_outputs(inputs, {{"--json", a.json_path}}, {folder});
  std::vector<std::string> files = {"results.json", "results.csv", "evaluations.json", "table5.csv"};
  if (plan.model_kind == calibration::ModelKind::recipe) {
    files.push_back("model/plant.h5");
    files.push_back("model/recipe.hash");
  }
  check_not_inputs(inputs, files_in(folder, files));
}

/// Four significant digits: the console summary.
std::string g(double v) { return support::format_number("%.4g", v); }

/// A DEM plan and its curve model, the plant read into `plant` (which the model points at: it must
/// outlive it). The plan is read twice: first with the catalogue's names and ranges (no plant needed),
/// so a bad plan stops before a recipe is built, then with the plant's own values; every job of its
/// conditions is checked before the first simulation.
std::unique_ptr<calibration::CurveModel> load_sim_plan(const fs::path& plan_file, calibration::ModelKind kind,
                                                       const calibration::Farm& farm,
                                                       const std::function<void(const std::string&)>& say,
                                                       const Args& a, calibration::Plan& plan,
                                                       std::optional<Model>& plant) {
  std::vector<calibration::ParamInfo> names;
  for (const auto& p : pull::model_params())
    names.push_back({p.name, p.unit, p.min, p.max, 0.5 * (p.min + p.max)});
  plan = calibration::load_plan(plan_file, names);
  check_plan_outputs(plan, a);
  const fs::path file = kind == calibration::ModelKind::recipe ? built_plant(plan, farm, say) : plan.model;
  plant = io::read_model(file);
  plan =
      calibration::load_plan(plan_file, calibration::pull_params(*plant, plan.quick));  // the plant's values
  auto sim = std::make_unique<calibration::SimModel>(*plant, file.string(), io::sha256_file(file), plan.quick,
                                                     plan.output / "simulations", plan.threads, say);
  std::vector<calibration::CurveModel::Job> probe;
  for (const auto& c : plan.conditions) {
    calibration::CurveModel::Job j;
    for (const auto& p : plan.params) j.params[p.name] = p.fixed;
    j.condition = c;
    probe.push_back(j);
  }
  for (const auto& j : sim->sim_jobs(probe)) {
    Model m = *plant;
    pull::BinConfig cfg = bin_config(plan.quick);
    pull::apply_variant(j.variant, m, cfg, plan.source.string());
    pull::PullSpec s = j.spec;
    if (plan.quick) pull::apply_quick(s);
    pull::validate_pull(m, cfg, s, file.string());
  }
  return sim;
}

/// The console summary: the optimum and each parameter's identifiability, or each factor's effect.
void print_result(const calibration::Plan& plan, const calibration::Evaluator& ev,
                  const calibration::MethodResult& result) {
  std::cout << calibration::method_name(plan.method) << ": " << ev.all().size() << " evaluations, "
            << ev.simulations() << " simulations (" << ev.reused_points()
            << " evaluations from an earlier run) -> " << plan.output.string() << "\n";
  if (result.optimum) {
    const auto& o = *result.optimum;
    std::cout << "optimum" << (result.optimum_step ? " at step " + g(*result.optimum_step) : std::string())
              << ": index " << g(o.index) << " (R_C " << g(o.r_c) << ", R_L " << g(o.r_l) << ", NRMSE_C "
              << g(o.nrmse_c) << ", NRMSE_L " << g(o.nrmse_l) << ")\n";
    for (std::size_t i = 0; i < plan.params.size(); ++i) {
      const auto& s = result.sensitivity[i];
      std::cout << "  " << plan.params[i].name << " = ";
      if (s.identifiable)
        std::cout << g(o.x[i]) << " " << plan.params[i].unit;
      else
        std::cout << "not identified (flat: index changes " << g(s.delta_index)
                  << " over a tenth of the range)";
      std::cout << "\n";
    }
  } else {
    for (const auto& s : result.sensitivity)
      std::cout << "  " << s.name << ": "
                << (plan.method == calibration::Method::plackett_burman ? "|effect| " : "index range ")
                << g(s.delta_index)
                << (s.identifiable
                        ? (plan.method == calibration::Method::plackett_burman ? " significant" : "")
                        : (plan.method == calibration::Method::plackett_burman ? " not significant"
                                                                               : " (flat)"))
                << "\n";
  }
}

void run_plan(const Args& a) {
  calibration::Farm farm;
  auto say = [&](const std::string& line) {
    if (!a.quiet && farm.rank() == 0) std::cerr << "calibrate: " << line << "\n";
  };
  const fs::path plan_file = a.plan;
  fs::path model_path;
  const auto kind = calibration::plan_model_kind(plan_file, &model_path);

  std::unique_ptr<calibration::CurveModel> model;
  std::optional<Model> plant;
  calibration::Plan plan;
  if (kind == calibration::ModelKind::analytic) {
    plan = calibration::load_plan(plan_file, calibration::surrogate_params());
    check_plan_outputs(plan, a);
    model = std::make_unique<calibration::SurrogateModel>();
  } else {
    model = load_sim_plan(plan_file, kind, farm, say, a, plan, plant);
  }
  if (farm.rank() == 0) fs::create_directories(plan.output);
  farm.barrier();
  say(std::string(calibration::method_name(plan.method)) + " over " + std::to_string(plan.params.size()) +
      " parameters, " + std::to_string(plan.conditions.size()) + " conditions, " + std::to_string(plan.measured.size()) +
      " measured curves" + (farm.size() > 1 ? ", " + std::to_string(farm.size()) + " MPI ranks" : ""));

  calibration::EvaluatorOptions eo;
  eo.progress = [&](const std::string& l) { say(l); };
  eo.resume = !a.fresh;
  calibration::Evaluator ev(plan, *model, farm, eo);
  const auto result = calibration::run_method(ev);

  if (farm.rank() == 0) {
    json summary = calibration::result_json(ev, result);
    const fs::path gp = a.no_plots ? fs::path() : calibration::gnuplot_on_path();
    summary["plots"] = calibration::write_report(ev, result, gp);
    const std::string text = summary.dump(2) + "\n";
    write_text_atomically(plan.output / "results.json", text);
    if (!a.json_path.empty()) write_text_atomically(a.json_path, text);
    print_result(plan, ev, result);
  }
}

void run(const Args& a) {
  if (a.plan.empty() == a.evaluations.empty())
    throw InputError("calibrate", a.plan.empty() ? "needs a plan or --evaluations" : "takes a plan or --evaluations, not both",
                     "run `plantdem calibrate PLAN.toml` or `plantdem calibrate --evaluations CSV`");
  if (!a.evaluations.empty()) return run_evaluations(a);
  run_plan(a);
}

}  // namespace

void register_calibrate(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("calibrate",
                                   "Calibrate contact parameters against bench curves (PLAN.toml, docs/calibration-plan.md), "
                                   "or analyse a climb of evaluations (--evaluations)");
  c->add_option("plan", args->plan, "Calibration plan (TOML)");
  c->add_option("--evaluations", args->evaluations,
                "CSV of evaluations: step,X1,X2,X3,X4,X5,F_C,R_C,F_L,R_L (SI units); no simulation");
  c->add_option("--fit", args->fit, "--evaluations: fit whose optima define the optimum step: quadratic (paper's text) or cubic");
  c->add_option("--json", args->json_path, "Write the results as JSON (also OUTPUT/results.json for a plan)");
  c->add_flag("--fresh", args->fresh, "Ignore the evaluations of an earlier run of the plan (pulls stay cached)");
  c->add_flag("--no-plots", args->no_plots, "Do not draw the plots (tables and JSON only)");
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
