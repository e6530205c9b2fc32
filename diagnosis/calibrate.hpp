#pragma once
// add-effect's calibration: the parameters of one effect (or of two named together) fitted to the measured curves by a
// derivative-free optimiser, through the project's curve model (analysis/curve_model.hpp).
//
// Rationale.
// - Objective: the RMSE of every measured curve against its simulated condition, pooled over curves and
//   channels (analysis/compare alignment: shift and zero offset re-estimated at each evaluation, as a
//   user comparing the new model would). A DEM pull is not smooth in its parameters (bonds break at
//   thresholds), so no gradients: NLopt's LN_BOBYQA (Powell 2009) within the effects table's ranges.
// - Coordinates: each parameter is mapped to [0, 1] over its range, in log where the range spans two
//   decades or more, so one trust-region radius suits every parameter.
// - The start is the effect's probe (diagnosis/candidates.hpp) or a given start; the initial step is
//   `initial_step` of each coordinate's unit range, kept inside the bounds.
// - Every evaluation simulates every measured condition in one batch; the best point seen is returned
//   (BOBYQA's last point is not always its best when the objective is noisy).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "diagnosis/candidates.hpp"

namespace plantdem::diagnosis {

/// Pooled error of a variant against the measured curves.
struct ErrorSummary {
  double rmse = 0.0;                   ///< N, all curves and channels
  std::vector<std::string> labels;     ///< condition labels, in conditions_of() order
  std::vector<double> rmse_by_condition;  ///< N
  std::vector<double> noise_by_condition; ///< N, pooled measured noise sigma
  double noise = 0.0;                  ///< N, pooled over all curves
};

/// Pairs each measured curve with the run of its condition (`runs` in conditions_of(measured) order) and
/// pools the RMSE (compare_curve per curve).
ErrorSummary pooled_error(const std::vector<analysis::Recording>& measured,
                          const std::vector<analysis::Recording>& runs, const analysis::CompareOptions& opt);

/// Simulates `v` at every measured condition (one batch) and returns its pooled error.
ErrorSummary evaluate(const std::vector<analysis::Recording>& measured, const pull::Variant& v,
                      const analysis::CurveModel& sim, const analysis::CompareOptions& opt);

struct CalibrationOptions {
  std::vector<std::string> params;      ///< parameters to fit (empty: the probe's calibrate list)
  std::map<std::string, double> start;  ///< start values (default: the probe, then table defaults)
  int max_evaluations = 40;
  double initial_step = 0.1;            ///< of each normalised coordinate
  double xtol = 1e-3;                   ///< of each normalised coordinate
  analysis::CompareOptions compare = loop_compare_options();
  std::function<void(const std::string&)> progress;  ///< one line per evaluation (may be empty)
};

struct CalibrationResult {
  std::string effect;                    ///< the effect's name (several: joined by ",")
  /// Calibrated values (SI) by PARAM (one effect) or EFFECT.PARAM (several); the others at their starts.
  std::map<std::string, double> params;
  std::vector<pull::EffectSetting> settings;  ///< each effect with every parameter set, as written into the model
  ErrorSummary before, after;
  int evaluations = 0;
  std::string stop_reason;
};

/// Fits the parameters of `effects` together (two effects a diagnosis named at once); `base` is the model
/// as it is (no effect of the list in it yet). With several effects, --params and --start keys are
/// EFFECT.PARAM. InputError for an unknown effect or parameter, a start outside the range, or an effect
/// already on or named twice.
CalibrationResult calibrate_effects(const std::vector<analysis::Recording>& measured, const pull::Variant& base,
                                    const std::vector<std::string>& effects, const analysis::CurveModel& sim,
                                    const CalibrationOptions& opt);

/// calibrate_effects() of one effect.
CalibrationResult calibrate_effect(const std::vector<analysis::Recording>& measured,
                                   const pull::Variant& base, const std::string& effect,
                                   const analysis::CurveModel& sim, const CalibrationOptions& opt);

}  // namespace plantdem::diagnosis
