#pragma once
// SYNTHETIC closed-form clamp-and-pull curves from X1-X5: a cheap stand-in for the DEM pull with which
// the calibration machinery itself is checked (the methods, the MPI farm, resume, identifiability) and
// its methods are compared in bench/. Not a model of the plant.
//
// Rationale (each parameter shapes the curves the way its bond does in the DEM pull, in one closed form):
// - Clamping (F_C, until-no-slip clamp of 300 N): from the touch at t0 = 0.05 s the force rises as
//   1 - exp(-(t - t0)/tau_c) with tau_c = 0.1 s (8e9 / X1) (a stiffer petiole bond grips sooner),
//   and relaxes by a fraction a = 0.4 (1e9 / X2) with a 0.2 s time constant (weaker petiole fibres give
//   way under the plates).
// - Pulling (F_L, from t0 + 0.05 s at the pull speed v): the corm-soil bonds stretch over a breakout
//   displacement d = X4 / X3 (critical stress over stiffness, m) with F_L = P (u/d)^1.5, P = X4 * 1e-3 m^2,
//   then the force falls over 10 mm of rise to the hanging weight of 10 N.
// - X5 (soil surface energy) has no effect here: the flat direction the identifiability check must
//   report as such. The physical ranges are the paper's Table 3; the model's own values its optimum.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "calibration/evaluator.hpp"

namespace plantdem::calibration {

/// X1-X5 with Table 3 ranges and the paper's calibrated values as the model's own.
std::vector<ParamInfo> surrogate_params();

/// The surrogate's curves at one condition (parameters not named take the model's own values).
analysis::Recording surrogate_curves(const std::map<std::string, double>& params, const analysis::PullCondition& c);

/// Writes the surrogate's curves as a bench CSV (marked synthetic in its header), atomically.
void write_surrogate_bench(const std::map<std::string, double>& params, double pull_speed,
                           const std::filesystem::path& csv);

class SurrogateModel : public CurveModel {
 public:
  std::vector<analysis::Recording> run(const std::vector<Job>& jobs) const override;
  std::string key() const override { return "surrogate=analytic-1"; }
};

}  // namespace plantdem::calibration
