#pragma once
// Root tensile properties for the root-anchorage effect (a fibre bundle of roots from the corm into
// the soil). The defaults below are computed from 45 real maize root tensile tests to failure
// (Meijer et al. 2024, Plant and Soil; table data_rootproperties.csv): the test
// RootData.DefaultsMatchTheMeasuredTable recomputes them from the table where it is present.
#include <filesystem>
#include <vector>

namespace plantdem::analysis {

/// Two-parameter Weibull distribution: P(X <= x) = 1 - exp(-(x / scale)^shape).
struct Weibull {
  double shape = 0.0;  ///< non-dimensional (Weibull modulus)
  double scale = 0.0;  ///< in the unit of the variable
  double median() const;
};

/// Maximum-likelihood Weibull fit (Newton iteration on the shape equation). Needs >= 3 positive values.
Weibull fit_weibull(const std::vector<double>& x);

struct RootProperties {
  double modulus_median = 0.0;        ///< Pa: yield stress / yield strain, median over the roots
  Weibull ultimate_strain;            ///< non-dimensional strain at failure
  Weibull ultimate_strength;          ///< Pa
  double diameter_median = 0.0;       ///< m
  std::size_t samples = 0;
};

/// Reads a table with columns `diameter [mm]`, `eps_ry [mm/mm]`, `eps_ru [mm/mm]`, `t_ry [MPa]`,
/// `t_ru [MPa]` (the Meijer et al. layout).
RootProperties read_root_properties(const std::filesystem::path& csv);

/// The defaults the root-anchorage effect uses, computed by read_root_properties on the measured table
/// and rounded to three significant figures.
RootProperties default_root_properties();

}  // namespace plantdem::analysis
