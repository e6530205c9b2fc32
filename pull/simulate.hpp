#pragma once
// Model variants and batches of pulls: the one entry point through which synth-bench, diagnose,
// add-effect and calibrate run simulations.
//
// Rationale.
// - A variant is the plant as given plus candidate effects switched on (effects/effect_table.hpp, each
//   with its parameters; a parameter not named takes its table default) and model parameters changed by
//   name (model_params(): X1-X5 of paper 3.1.2 and the contact parameters). The model file itself is
//   never edited by a variant; apply_variant() makes the changed Model / BinConfig, and the effects act
//   through hooks of run_pull.
// - A job is one variant at one condition (PullSpec: speed, clamp mode, clamp force). simulate() runs a
//   batch of jobs on the machine's cores (one pull per thread), settles each distinct bed once, and keeps
//   every finished pull in a cache folder keyed by everything that shapes it (plant content, variant,
//   spec, configuration, engine version), so an interrupted loop resumes from the pulls already done and
//   the same variant is never simulated twice.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "pull/effect_hooks.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace plantdem::pull {

/// The plant as given, with effects switched on and model parameters changed.
struct Variant {
  std::vector<EffectSetting> effects;
  /// Model parameter values by name (see model_params()); a name not given keeps the model's value.
  std::map<std::string, double> params;
};

/// A model parameter a variant may change: X1-X5 (paper 3.1.2; SI, X5 as printed) and contact parameters.
struct ModelParam {
  std::string name;         ///< "X1", ..., "X5", "petiole_steel.static_friction", ...
  std::string unit;         ///< SI unit ("N/m^3", "Pa", "-")
  double min = 0.0, max = 0.0;  ///< physical range (and the calibration bound); paper Table 4 for X1-X5
  std::string description;
  /// The parameter acts while the bed settles (a soil contact), so a change settles a new bed; the
  /// others (bonds, cohesion, plate friction) act from the pull on and reuse the bed as given.
  bool shapes_bed = false;
};
const std::vector<ModelParam>& model_params();
/// The parameter called `name`; InputError (where) listing the known names when there is none.
const ModelParam& find_model_param(const std::string& name, const std::string& where);
/// The value of parameter `name` in the plant and bin as given.
double model_param_value(const Model& plant, const BinConfig& cfg, const std::string& name);

/// Validates the variant (known effect and parameter names, values in range; InputError naming `where`)
/// and applies its model parameters to copies of the plant and the bin configuration.
void apply_variant(const Variant& v, Model& plant, BinConfig& cfg, const std::string& where);

/// A stable text key of the variant (sorted names, values to 17 digits): part of the cache key.
std::string variant_key(const Variant& v);

/// One `--set` assignment added to the variant: "X3=7e6" or "soil_soil.static_friction=0.4" (a model
/// parameter, model_params()), or "EFFECT.PARAM=VALUE" for an effect the variant already switches on.
/// InputError naming `where` (the option) for a malformed assignment, an unknown name, an effect not
/// switched on, or a value out of range.
void add_assignment(Variant& v, const std::string& assignment, const std::string& where);

/// The effects a pull of `plant` under variant `v` runs with: the plant's own (Model::effects), then the
/// variant's; a variant effect of the same name as a plant effect replaces it (a recalibration).
std::vector<EffectSetting> merged_effects(const Model& plant, const Variant& v);

struct SimJob {
  Variant variant;
  PullSpec spec;  ///< condition (speed, mode, clamp_force) and sample interval; run_dir is ignored
};

struct SimOptions {
  bool quick = true;                  ///< quick_bin() and apply_quick(), or the paper's bin
  int threads = 0;                    ///< cores for the batch (0: all); one pull per core
  std::filesystem::path cache_dir;    ///< finished pulls (empty: no cache)
  std::filesystem::path bed_cache;    ///< settled beds (empty: default_bed_cache())
  Progress progress;                  ///< progress lines (may be empty)
};

/// The default folder of finished pulls: pulls/ inside default_bed_cache().
std::filesystem::path default_pull_cache();

/// The cache key of one job (64 hex digits): SHA-256 of the plant's content (provenance excluded), the
/// variant key, the merged effects, the spec and the bin configuration as simulate() runs them (after
/// apply_quick when quick), the engine version and the engine build (SHA-256 of the running executable).
std::string job_key(const Model& plant, const SimJob& job, const SimOptions& opt);

/// The cache file's text of a finished pull (JSON: summary scalars and the sample columns; doubles
/// round-trip exactly) and its reading back. `spec` is the job's spec (the key already fixes it);
/// parse_result returns nullopt for a file that is not a complete cache entry of this format.
std::string result_cache_text(const PullResult& r, const std::string& key);
std::optional<PullResult> parse_result_cache(const std::string& text, const std::string& key, const PullSpec& spec);

/// Runs every job (cached ones are read back), in parallel; results in job order. Throws InputError for
/// a bad variant or spec before any job runs.
std::vector<PullResult> simulate(const Model& plant, const std::string& plant_where, const std::vector<SimJob>& jobs,
                                 const SimOptions& opt);

/// The pull's sensor series as a Recording (t, F_L, F_L1, F_L2, F_C, eta in SI; condition from the spec),
/// what analysis/compare and the loop's fits read; `source` names it in messages.
analysis::Recording to_recording(const PullResult& r, const std::string& source);

}  // namespace plantdem::pull
