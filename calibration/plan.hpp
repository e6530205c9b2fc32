#pragma once
// A calibration plan (docs/calibration-plan.md): what is calibrated against what, and how.
//
// Rationale.
// - The plan is the only place that knows the TOML format. Everything a calibration needs is parsed and
//   checked here, before a single simulation runs: parameter names against the catalogue of the model
//   (pull::model_params() for a DEM plant), ranges (lower < upper, inside the physical range), levels
//   inside the range, the measured files (read with their conditions, every channel the index needs),
//   the conditions the plan asks for against the measured data, and the design's capacity (a 12-run
//   Plackett-Burman design screens at most 10 factors when one column is kept as a dummy for the error).
// - Every error names "PLAN:LINE" of the key (toml++ keeps source regions) or the measured file, and the
//   fix.
// - The paper's Table 4 is the default single-factor plan: a single_factor plan without parameters
//   gets X1-X5 with Table 4's levels and fixed values (the fixed X1 is printed "0.8 x 10^9", below the
//   range of Table 3 and below its own levels; read as 8.0 x 10^9, the fourth level).
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/compare.hpp"

namespace plantdem::calibration {

/// A parameter the model can change, as the plan checks it (pull::ModelParam without the DEM types).
struct ParamInfo {
  std::string name;
  std::string unit;
  double min = 0.0, max = 0.0;  ///< physical range
  double value = 0.0;           ///< the model's own value (the fixed value when the plan gives none)
};

enum class Method { single_factor, plackett_burman, steepest_ascent, bobyqa };
const char* method_name(Method m);

/// The index a calibration maximises (all averaged over the measured conditions).
enum class IndexKind {
  pearson,  ///< (R_C + R_L) / 2: the paper's Pearson r of clamping and pulling curves (eqs 18-19)
  nrmse,    ///< -(NRMSE_C + NRMSE_L) / 2: normalised RMS errors (a perfect fit scores 0)
  mix,      ///< w_r (R_C + R_L) / 2 - w_n (NRMSE_C + NRMSE_L) / 2
};
const char* index_name(IndexKind k);

struct IndexSpec {
  IndexKind kind = IndexKind::pearson;
  double weight_pearson = 1.0;  ///< mix only
  double weight_nrmse = 1.0;    ///< mix only
  /// The index from the condition-averaged curve scores.
  double value(double r_c, double r_l, double nrmse_c, double nrmse_l) const;
};

struct PlanParam {
  std::string name, unit;
  double lower = 0.0, upper = 0.0;  ///< calibration range (SI)
  double fixed = 0.0;               ///< value while other factors vary (single_factor), and outside a design
  double start = 0.0;               ///< bobyqa start (default: middle of the range)
  std::vector<double> levels;       ///< single_factor levels
  std::string where;                ///< "PLAN:LINE" of its table
};

/// What produces the simulated curves.
enum class ModelKind {
  model_file,  ///< a plant model (HDF5)
  recipe,      ///< a plant recipe, built once before the calibration
  analytic,    ///< the closed-form bench curves of calibration/surrogate.hpp (checks of the machinery)
};

struct Plan {
  std::filesystem::path source;     ///< the plan file
  ModelKind model_kind = ModelKind::model_file;
  std::filesystem::path model;      ///< model file or recipe (resolved against the plan's folder)
  bool quick = true;                ///< quick configuration of the pull, or the paper's bin
  std::vector<std::filesystem::path> measured_files;
  std::vector<analysis::Recording> measured;       ///< read and checked
  std::vector<analysis::PullCondition> conditions; ///< distinct conditions of the measured curves, sorted
  std::vector<PlanParam> params;
  IndexSpec index;
  Method method = Method::bobyqa;
  int steps = 11;                   ///< steepest_ascent: m (paper: 11)
  std::string fit = "quadratic";    ///< steepest_ascent: fit whose optima define the optimum step
  int max_evaluations = 60;         ///< bobyqa: budget of evaluations (each runs every condition)
  double initial_step = 0.25;       ///< bobyqa: first trust radius, fraction of each range
  double alpha = 0.05;              ///< plackett_burman: significance level
  double flat_threshold = 1e-4;    ///< index change over a tenth of a range below which a parameter is flat
  int threads = 0;                  ///< cores (0: all)
  std::filesystem::path output;     ///< results folder (tables, plots, evaluations, simulation cache)
  std::string where_method;         ///< "PLAN:LINE" of [method]
};

/// The paper's Table 4: single-factor levels and fixed values of X1-X5 (SI, X5 as printed), over the
/// ranges `catalogue` holds for them (pull::model_params() for a DEM plant, whose X1-X5 ranges are the
/// spans of Table 4's levels). InputError naming `where` when the catalogue lacks one of X1-X5.
std::vector<PlanParam> table4_params(const std::vector<ParamInfo>& catalogue, const std::string& where);

/// Reads and checks the plan. `catalogue` lists the parameters the model can change (for a DEM plant:
/// pull::model_params() with the plant's values). Throws InputError naming the plan (or measured file)
/// line, key and fix.
Plan load_plan(const std::filesystem::path& file, const std::vector<ParamInfo>& catalogue);

/// Reads only [model] (the CLI must know the model kind before it can list its parameters).
ModelKind plan_model_kind(const std::filesystem::path& file, std::filesystem::path* model = nullptr);

}  // namespace plantdem::calibration
