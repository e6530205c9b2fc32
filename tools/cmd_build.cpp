// `plantdem build RECIPE.toml -o PLANT.h5 [--json REPORT.json]`: a whole taro plant from a recipe
// (docs/recipe-format.md) into one model file (docs/model-format.md, schema 2) with an XDMF view and
// exports beside it. The recipe is parsed and validated before any work, and nothing is written
// unless the whole plant could be built.
//
// `--target-modulus PA` first chooses the petiole bond stiffness (the paper's X1, S_n, with S_t by the
// recipe's S_t / S_n) so that the virtual three-point bending test (builder/bend_test.hpp) of the main
// petiole gives that modulus within 5 %, and builds the plant with it; the chosen stiffness is in the
// model's bond kinds and provenance and, with every test of the iteration, in the report
// (`bend_calibration`).
#include <iostream>
#include <memory>

#include "builder/bend_test.hpp"
#include "builder/recipe.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"
#include "tools/bend_report.hpp"
#include "tools/commands.hpp"
#include "tools/plant_job.hpp"

namespace plantdem::tools {

namespace {

struct BuildArgs {
  std::string recipe, output, json_path;
  bool no_exports = false, quiet = false;
  double target_modulus = 0.0;
  bool has_target = false;  ///< --target-modulus given
  double bend_span_mm = 40.0;
};

/// Calibrates the petiole bond of `job.recipe` to the target modulus and records it in the job.
void calibrate_petiole_bond(PlantJob& job, double target, double span_mm, const std::function<void(const std::string&)>& progress) {
  check_target_modulus(target, "e.g. --target-modulus 1.67e8 (paper Table 1) or 16.69e6 (the paper's text)");
  builder::BendSetup s = builder::bend_setup_from_recipe(job.recipe);
  set_target_modulus(s, target);
  builder::BendOptions o;
  o.span = span_mm * 1e-3;
  if (!(o.span > 0.0) || o.span > o.segment_length)
    throw InputError("--bend-span", "is " + std::to_string(span_mm) + " mm; the span must be positive and at most the " +
                     std::to_string(o.segment_length * 1e3) + " mm segment", "e.g. --bend-span 40");
  if (progress)
    progress("calibrating the petiole bond stiffness to E = " + support::exact(target) +
             " Pa (virtual bending of " + s.petiole_name + ")");
  const builder::BondCalibration c = builder::calibrate_bond_stiffness(s, target, o);
  job.recipe.petiole_petiole.normal_stiffness = c.bond.normal_stiffness;
  job.recipe.petiole_petiole.shear_stiffness = c.bond.shear_stiffness;
  job.extra_parameters["target_modulus_pa"] = support::exact(target);
  job.extra_parameters["calibrated_petiole_normal_stiffness_n_m3"] = support::exact(c.bond.normal_stiffness);
  job.extra_parameters["calibrated_petiole_shear_stiffness_n_m3"] = support::exact(c.bond.shear_stiffness);
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& st : c.steps)
    steps.push_back({{"normal_stiffness_n_m3", st.normal_stiffness},
                     {"shear_stiffness_n_m3", st.shear_stiffness},
                     {"modulus_pa", st.modulus}});
  builder::BendSetup final_setup = s;
  final_setup.bond = c.bond;
  job.report_extra["bend_calibration"] = {
      {"target_modulus_pa", target},
      {"tolerance", c.tolerance},
      {"recipe_normal_stiffness_n_m3", s.bond.normal_stiffness},
      {"recipe_shear_stiffness_n_m3", s.bond.shear_stiffness},
      {"normal_stiffness_n_m3", c.bond.normal_stiffness},
      {"shear_stiffness_n_m3", c.bond.shear_stiffness},
      {"steps", steps},
      {"test", bend_report_json(final_setup, o, c.final_test, false)},
  };
  if (progress)
    progress("petiole bond S_n = " + support::exact(c.bond.normal_stiffness) + " N/m^3 gives E = " +
             support::exact(c.final_test.modulus) + " Pa after " + std::to_string(c.steps.size()) + " tests");
}

void run_build(const BuildArgs& a) {
  PlantJob job;
  job.recipe = builder::parse_recipe(a.recipe);
  job.output = a.output;
  job.json = a.json_path;
  job.source_file = a.recipe;
  job.exports = !a.no_exports;
  if (job.output.extension() != ".h5")
    throw InputError("-o", "model file '" + a.output + "' must end in .h5", "e.g. -o plant.h5");
  // Neither the model, its exports nor the report may be the recipe or a corm file the recipe reads,
  // or one another; all must be writable: checked before the calibration or the build.
  std::vector<NamedPath> inputs = {{"RECIPE", a.recipe}};
  for (auto& in : recipe_inputs(job.recipe)) inputs.push_back(std::move(in));
  check_outputs(inputs, job_outputs(job));
  auto progress = [&](const std::string& line) {
    if (!a.quiet) std::cerr << "build: " << line << "\n";
  };
  if (a.has_target) calibrate_petiole_bond(job, a.target_modulus, a.bend_span_mm, progress);
  const auto report = run_plant_job(job, progress);
  for (const auto& w : report["warnings"]) std::cerr << "plantdem: warning: " << w.get<std::string>() << "\n";
  if (!a.quiet) {
    std::cerr << "build: " << report["particles"]["count"] << " particles, " << report["bonds"]["count"]
              << " bonds (paper: 5876;";
    for (const auto& [k, v] : report["bonds"]["by_kind"].items()) std::cerr << ' ' << k << ' ' << v;
    std::cerr << "), mass " << report["total_mass_kg"].get<double>() << " kg -> " << a.output << "\n";
  }
}

}  // namespace

void register_build(CLI::App& app) {
  auto args = std::make_shared<BuildArgs>();
  CLI::App* c = app.add_subcommand("build", "Build a whole plant model (corm, petioles, leaves, bonds) from a recipe");
  c->add_option("recipe", args->recipe, "Plant recipe (TOML, docs/recipe-format.md)")->required();
  c->add_option("-o,--output", args->output, "Model file to write (.h5); .xdmf, CSV and LIGGGHTS exports go beside it")
      ->required();
  c->add_option("--json", args->json_path, "Write the build report as JSON");
  c->add_flag("--no-exports", args->no_exports, "Write the model only (no XDMF, CSV, LIGGGHTS files)");
  c->add_option("--target-modulus", args->target_modulus,
                "Choose the petiole bond stiffness so the virtual bending test gives this modulus, Pa (paper: "
                "1.67e8 in Table 1, 16.69e6 in the text)");
  c->add_option("--bend-span", args->bend_span_mm, "Support span of that test, mm (default 40, see docs/bend.md)");
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args, c] {
    args->has_target = c->count("--target-modulus") > 0;
    run_build(*args);
  });
}

}  // namespace plantdem::tools
