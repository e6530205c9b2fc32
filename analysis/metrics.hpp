#pragma once
// Curve comparison metrics between a measured and a simulated force curve: the paper's Pearson r
// (eqs 18-19), RMSE and normalised RMSE, peak force error and time of peak, impulse error, after
// alignment on a common time base with an estimated time shift and zero offset.
#include <vector>

#include "support/recorded_series.hpp"

namespace plantdem::analysis {

/// A sampled curve (support/recorded_series.hpp): times (s, strictly increasing) and values.
using Series = support::Series;

/// Pearson's correlation coefficient (paper eqs 18-19); 0 when either series is constant.
double pearson(const std::vector<double>& a, const std::vector<double>& b);

/// Linear interpolation of `s` at times `t` (held constant outside its range).
std::vector<double> resample(const Series& s, const std::vector<double>& t);

/// Trapezoidal integral of y dt (N s for a force).
double impulse(const Series& s);

struct AlignOptions {
  double max_shift = 0.5;        ///< s: largest time shift searched either way
  double shift_resolution = 1e-3;///< s
  /// Samples of the measured curve, from its start, whose median is taken as its zero offset
  /// (load cells read non-zero before the pull starts). 0 disables the offset correction.
  int baseline_samples = 0;
};

struct CurveMetrics {
  double shift = 0.0;            ///< s: simulated time + shift lines up with measured time
  double offset = 0.0;           ///< measured zero offset removed before comparing (channel unit)
  double pearson_r = 0.0;
  double rmse = 0.0;             ///< channel unit
  double nrmse = 0.0;            ///< rmse / (max - min) of the measured curve
  double peak_measured = 0.0, peak_simulated = 0.0;
  double peak_error = 0.0;       ///< relative: (simulated - measured) / measured
  double t_peak_measured = 0.0, t_peak_simulated = 0.0;  ///< s, measured time base
  double impulse_measured = 0.0, impulse_simulated = 0.0;
  double impulse_error = 0.0;    ///< relative
  std::size_t samples = 0;       ///< samples on the common time base
};

/// The shift s in [-max, max] maximising Pearson r between measured(t) and simulated(t - s) over
/// their overlap.
double estimate_shift(const Series& measured, const Series& simulated, const AlignOptions& opt);

/// Aligns (shift, offset), resamples the simulated curve at the measured times inside the overlap, and
/// computes every metric. Throws InputError if the overlap has fewer than 3 samples.
CurveMetrics compare_curves(const Series& measured, const Series& simulated, const AlignOptions& opt);

}  // namespace plantdem::analysis
