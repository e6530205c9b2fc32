// `plantdem build RECIPE.toml -o PLANT.h5 [--json REPORT.json]`: a whole taro plant from a recipe
// (docs/recipe-format.md) into one model file (docs/model-format.md, schema 2) with an XDMF view and
// exports beside it. The recipe is parsed and validated before any work, and nothing is written
// unless the whole plant could be built.
#include <iostream>
#include <memory>

#include "builder/recipe.hpp"
#include "solver/error.hpp"
#include "tools/commands.hpp"
#include "tools/plant_job.hpp"

namespace plantdem::tools {

namespace {

struct BuildArgs {
  std::string recipe, output, json_path;
  bool no_exports = false, quiet = false;
};

void run_build(const BuildArgs& a) {
  PlantJob job;
  job.recipe = builder::parse_recipe(a.recipe);
  job.output = a.output;
  job.json = a.json_path;
  job.source_file = a.recipe;
  job.exports = !a.no_exports;
  auto progress = [&](const std::string& line) {
    if (!a.quiet) std::cerr << "build: " << line << "\n";
  };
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
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args] { run_build(*args); });
}

}  // namespace plantdem::tools
