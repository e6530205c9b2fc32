#pragma once
// One plant from a recipe to its files: shared by `plantdem build` and every model of `plantdem library`.
// Everything is computed before the first file is written, and each file is written atomically, so a
// failure (or an interrupted library) leaves no half-written model.
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "builder/recipe.hpp"
#include "solver/output_paths.hpp"

namespace plantdem::tools {

struct PlantJob {
  builder::PlantRecipe recipe;
  std::filesystem::path output;         ///< MODEL.h5; exports go beside it
  std::filesystem::path json;           ///< report file (empty: none)
  std::string source_file;              ///< recipe or library file, for provenance
  std::map<std::string, std::string> extra_parameters;  ///< e.g. the library's varied keys
  bool exports = true;                  ///< XDMF, CSV and LIGGGHTS files beside the model
  std::string input_hash;               ///< library: hash of every input, stored in the report
  nlohmann::json report_extra = nlohmann::json::object();  ///< more report keys (e.g. bend_calibration)
};

/// Builds and writes the plant; returns the report (also written to job.json when set).
nlohmann::json run_plant_job(const PlantJob& job, const std::function<void(const std::string&)>& progress);

/// The files a recipe reads: its corms' scans and model files, each named by the recipe's place of it
/// ("corm (recipe.toml:12)"), for check_outputs.
std::vector<NamedPath> recipe_inputs(const builder::PlantRecipe& recipe);

/// The files run_plant_job writes for `job`: the model (named `model_option`), its exports beside it
/// (when job.exports) and the report (job.json, named `json_option`), for check_outputs.
std::vector<NamedPath> job_outputs(const PlantJob& job, const std::string& model_option = "-o",
                                   const std::string& json_option = "--json");

/// Hex FNV-1a 64 of a text (input hashes of the library: not cryptographic, only change detection).
std::string text_hash(const std::string& text);

}  // namespace plantdem::tools
