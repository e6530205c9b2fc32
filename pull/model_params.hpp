#pragma once
// The model parameters a variant may change by name: X1-X5 of paper 3.1.2 and the contact parameters
// of the pairs that carry the pull, each with its unit, physical range and what it means.
//
// Rationale.
// - X1, X2 are the petiole_petiole bond kind of the plant (S_n = S_t = X1, sigma_max = tau_max = X2:
//   the paper sets them equal, 2.3.3); X3, X4 the soil-plant bond of the bin (SoilContact); X5 is given
//   as printed in the paper and turned into the engine's surface energy as pull/taro_defaults.hpp reads
//   it (gamma = X5 x 1e-6 / 2), times the bin's soil radius over the paper's (the quick bin scales
//   gamma with R, soil_bed.hpp), so one X5 means the same soil in both configurations. Their ranges
//   are the paper's single-factor levels (Table 4; its Table 3 ranges are not in the text).
// - The contact parameters are Table 2 pairs; a pair the model lacks is added with the paper's values
//   before it is changed.
// - A parameter that acts while the bed settles (a soil contact) shapes the bed: a change of it settles
//   a new bed; the others act from the pull on and reuse the bed of the plant as given.
#include <string>
#include <vector>

#include "pull/soil_bed.hpp"
#include "solver/model.hpp"

namespace plantdem::pull {

/// A model parameter a variant may change: X1-X5 (paper 3.1.2; SI, X5 as printed) and contact parameters.
struct ModelParam {
  std::string name;             ///< "X1", ..., "X5", "petiole_steel.static_friction", ...
  std::string unit;             ///< SI unit ("N/m^3", "Pa", "-")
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

/// InputError (where) naming the parameter, its unit and range when `v` is outside the range or not finite.
void check_model_param(const ModelParam& p, double v, const std::string& where);
/// Sets parameter `name` (known, `v` checked) to `v` in the plant and bin copies.
void set_model_param(const std::string& name, double v, Model& plant, BinConfig& cfg,
                     const std::string& where);

}  // namespace plantdem::pull
