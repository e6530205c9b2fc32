#pragma once
// What produces simulated bench curves, for every loop that compares a model with measured curves:
// calibrate's methods, diagnose and add-effect.
//
// Rationale.
// - One interface for the DEM pull (pull::simulate behind calibration/sim_model.hpp and
//   diagnosis/simulator.hpp) and for closed forms (calibration/surrogate.hpp, the tests' fixtures), so
//   the loops never know which one runs.
// - It lives in analysis/, below both loops, because a job is plain data: effects with their parameters
//   (EffectSetting, as a model file stores them), model parameters by name (pull::model_params() for a
//   DEM plant) and the condition of a measured curve. Validating the names is the implementation's job.
// - A batch goes in at once, so an implementation can run its jobs in parallel (pull::simulate runs
//   one pull per core); the recordings come back in job order.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "solver/model.hpp"

namespace plantdem::analysis {

/// One simulation: the model with effects switched on and model parameters changed by name, at the
/// condition of a measured curve.
struct CurveJob {
  std::vector<EffectSetting> effects;    ///< switched on in addition to the model's own
  std::map<std::string, double> params;  ///< model parameter values by name; the rest as the model has them
  PullCondition condition;
  /// Realisation of the soil bed (0: the model's own). Closed-form models have no bed and ignore it.
  std::uint64_t bed_seed = 0;
};

class CurveModel {
 public:
  using Job = CurveJob;
  virtual ~CurveModel() = default;
  /// One recording per job, in job order.
  virtual std::vector<Recording> run(const std::vector<Job>& jobs) const = 0;
};

}  // namespace plantdem::analysis
