#pragma once
// Evaluations of parameter sets: every method of calibration/methods.hpp asks for batches of points
// and gets back, per point, the condition-averaged curve scores and the index.
//
// Rationale.
// - A point is one value per plan parameter (plan order, SI). Evaluating it means one simulation per
//   measured condition (a job), each compared with every measured curve of its condition
//   (analysis::compare_curve: Pearson r and NRMSE of F_C and F_L after alignment), averaged over the
//   repeats, then over the conditions. F_C and F_L of a job are the peaks of its simulated curves
//   (what the paper's Table 5 lists), averaged over the conditions.
// - Parallel: a batch's jobs (points x conditions) run together: on the machine's cores inside the curve
//   model (pull::simulate runs one pull per core), and under `mpirun -np N` as a static task farm: job k
//   runs on rank k mod N; the six scores of every job are summed over the ranks (a job's scores are
//   zero on every other rank, so the sum is exact) and every rank continues with the same numbers, so
//   sequential methods (BOBYQA) take the same path on every rank and the results equal a serial run's.
//   Only rank 0 writes files.
// - Resume: every evaluated point is kept in OUTPUT/evaluations.json, rewritten atomically after each
//   batch, keyed by the exact values (17 significant digits) and a context (model, measured files,
//   conditions, parameter names and configuration). An interrupted calibration re-reads it and
//   re-runs only points not in it; the pulls of a point interrupted mid-batch come back from the
//   simulation cache of pull::simulate.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "analysis/curve_model.hpp"
#include "calibration/farm.hpp"
#include "calibration/plan.hpp"

namespace plantdem::calibration {

using Point = std::vector<double>;

/// Scores of one simulated curve pair against the measured curves of its condition.
struct JobScore {
  double r_c = 0.0, r_l = 0.0;          ///< Pearson r of F_C and F_L
  double nrmse_c = 0.0, nrmse_l = 0.0;  ///< NRMSE of F_C and F_L
  double f_c = 0.0, f_l = 0.0;          ///< N, peaks of the simulated F_C and F_L
};

struct Evaluation {
  Point x;
  std::vector<JobScore> conditions;  ///< per plan condition
  double r_c = 0.0, r_l = 0.0, nrmse_c = 0.0, nrmse_l = 0.0, f_c = 0.0, f_l = 0.0;  ///< condition means
  double index = 0.0;
};

/// The project's curve model (analysis/curve_model.hpp) with what a resumed calibration needs besides:
/// one Recording per (point, condition) job, and a key of the model.
class CurveModel : public analysis::CurveModel {
 public:
  /// Text naming everything about the model that shapes its curves (part of the resume context).
  virtual std::string key() const = 0;
};

/// Scores of a simulated recording against the measured curves of the same condition.
JobScore score_job(const analysis::Recording& simulated, const std::vector<const analysis::Recording*>& measured);

/// Averages the per-condition scores and applies the index.
void finish_evaluation(Evaluation& e, const IndexSpec& index);

struct EvaluatorOptions {
  std::function<void(const std::string&)> progress;  ///< progress lines (rank 0 only; may be empty)
  bool resume = true;  ///< read OUTPUT/evaluations.json (false: start afresh and overwrite it)
};

/// Batches of points for the methods: cache, farm, scoring, the evaluations file.
class Evaluator {
 public:
  Evaluator(const Plan& plan, CurveModel& model, const Farm& farm, EvaluatorOptions opt);
  /// Index of each point; every point's Evaluation is kept (all()).
  std::vector<Evaluation> evaluate(const std::vector<Point>& points);
  Evaluation evaluate_one(const Point& p) { return evaluate({p}).front(); }
  /// Every distinct point evaluated, in the order first asked for.
  const std::vector<Evaluation>& all() const { return order_; }
  /// Simulations asked for (points x conditions, each distinct point once) and how many came from a
  /// previous run's evaluations file.
  std::size_t simulations() const { return order_.size() * plan_->conditions.size(); }
  std::size_t reused_points() const { return reused_; }
  const Plan& plan() const { return *plan_; }
  const Farm& farm() const { return *farm_; }

 private:
  void save() const;
  const Plan* plan_;
  CurveModel* model_;
  const Farm* farm_;
  EvaluatorOptions opt_;
  std::string context_;
  std::map<std::string, Evaluation> known_;   ///< by point key: from the file and this run
  std::map<std::string, bool> asked_;          ///< points already in order_
  std::vector<Evaluation> order_;
  std::size_t reused_ = 0;
};

/// Exact text key of a point (17 significant digits per value).
std::string point_key(const Point& p);

}  // namespace plantdem::calibration
