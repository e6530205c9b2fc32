#pragma once
// The calibration methods of a plan (paper sections 2.3.3-3.1.2 and one better optimizer), each on an
// Evaluator: single-factor sweeps (Table 4), the 12-run Plackett-Burman screen, the steepest-ascent
// climb (eqs 20-22, fits eqs 25-26), and BOBYQA (NLopt LN_BOBYQA) over every parameter at once.
//
// Rationale.
// - Batches: every method hands the Evaluator all the points it can name at once (the sweep's levels,
//   the design's 12 runs, the climb's m steps, the 2n neighbours of a sensitivity check), so they run in
//   parallel; BOBYQA is sequential by nature and batches the conditions of each evaluation.
// - BOBYQA works in normalised coordinates u = (x - lower) / (upper - lower) in [0, 1]^n, so one trust
//   radius suits parameters whose units differ by ten orders of magnitude; it starts from each
//   parameter's start value (default: the middle of its range) with a first radius of initial_step.
// - Identifiability: at the optimum each parameter is moved by a tenth of its range either way (inside
//   the bounds) with the others held; the largest index change is its sensitivity. Below the plan's
//   flat_threshold the curves cannot tell its value, and it is reported as not identified (no value)
//   rather than with the optimizer's arbitrary resting point.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/evaluator.hpp"

namespace plantdem::calibration {

struct Sensitivity {
  std::string name;
  double delta_index = 0.0;  ///< largest |index change| over +-10 % of the range
  bool identifiable = true;
};

struct MethodResult {
  nlohmann::json result = nlohmann::json::object();  ///< method-specific findings
  std::optional<Evaluation> optimum;                 ///< the calibrated point, evaluated
  std::optional<double> optimum_step;                ///< steepest ascent: the step of the optimum
  std::vector<Sensitivity> sensitivity;              ///< at the optimum
  std::size_t simulations_method = 0;                ///< before the sensitivity check
};

MethodResult run_single_factor(Evaluator& ev);
MethodResult run_plackett_burman(Evaluator& ev);
MethodResult run_steepest_ascent(Evaluator& ev);
MethodResult run_bobyqa(Evaluator& ev);
/// The plan's method.
MethodResult run_method(Evaluator& ev);

/// The sensitivity of the index to each parameter at `x` (one batch of up to 2n points).
std::vector<Sensitivity> sensitivity_at(Evaluator& ev, const Point& x, const Evaluation& at);

/// The calibration's JSON summary (no timing, no rank: the same for serial and MPI runs).
nlohmann::json result_json(const Evaluator& ev, const MethodResult& r);

/// Table-5-like CSV of every evaluation in the order asked: run, parameters, F_C, R_C, F_L, R_L,
/// NRMSE_C, NRMSE_L, index (SI).
std::string evaluations_csv(const Evaluator& ev);

}  // namespace plantdem::calibration
