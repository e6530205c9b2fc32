#pragma once
// NLopt's derivative-free bound-constrained search (BOBYQA, Powell 2009) behind one call, for the
// calibration methods and add-effect's fit.
//
// Rationale.
// - A simulated pull is not smooth in its parameters (bonds break at thresholds), so the optimisers use
//   no gradients; the callers map their parameters to unit coordinates, so bounds, steps and the step
//   tolerance are given per coordinate.
// - The objective may throw (a failed simulation): the exception stops the search at once and is
//   rethrown from bobyqa() after NLopt returns, so no evaluation is wasted and nothing is swallowed.
// - One call, the same NLopt settings whoever calls it: bounds, initial steps, absolute step tolerance,
//   evaluation budget, minimum or maximum. The result keeps NLopt's own stop code, so each caller words
//   the stop reason (and decides which codes are failures) as its output has always done.
#include <functional>
#include <string>
#include <vector>

namespace plantdem::support {

/// NLopt's result codes (nlopt_result), under the names the callers test.
enum class BobyqaStop {
  success = 1,
  stopval_reached = 2,
  ftol_reached = 3,
  xtol_reached = 4,
  maxeval_reached = 5,
  maxtime_reached = 6,
  failure = -1,
  invalid_args = -2,
  out_of_memory = -3,
  roundoff_limited = -4,
  forced_stop = -5,
};

struct BobyqaSettings {
  std::vector<double> lower, upper;  ///< bounds, one per coordinate
  std::vector<double> initial_step;  ///< first step, one per coordinate
  double xtol_abs = 1e-4;            ///< stop when a step moves every coordinate less than this
  int max_evaluations = 0;           ///< budget of objective calls
  bool maximise = false;             ///< maximise the objective (else minimise)
  /// One coordinate: a line search with COBYLA instead (the calibration methods' choice; add-effect
  /// runs BOBYQA whatever the dimension).
  bool cobyla_for_one = false;
};

struct BobyqaResult {
  std::vector<double> x;  ///< NLopt's final point
  double value = 0.0;     ///< objective at x, as NLopt reports it
  BobyqaStop stop = BobyqaStop::failure;
  std::string stop_text;  ///< nlopt_result_to_string of the stop code
  std::string algorithm;  ///< "LN_BOBYQA" or "LN_COBYLA"
};

/// Runs the search from `start` (inside the bounds). A throw from `f` is rethrown here after NLopt has
/// stopped. Throws std::runtime_error when NLopt cannot create the optimiser.
BobyqaResult bobyqa(const std::function<double(const std::vector<double>&)>& f, std::vector<double> start,
                    const BobyqaSettings& s);

}  // namespace plantdem::support
