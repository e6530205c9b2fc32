#pragma once
// Elastic modulus from a three-point bending test of a hollow petiole (paper eqs 2-3):
//   E = F L^3 / (48 S I),  I = pi (d^4 - (d - 2h)^4) / 64
// (eq 2 as printed lost the denominator 64 of I; restored here, as the units require). F/S is the slope of
// the elastic part of the load-deflection curve, found as the steepest straight window before the peak load
// (the tangent-modulus convention of flexure standards), which ignores the seating toe at the start.
#include <filesystem>
#include <vector>

namespace plantdem::analysis {

/// Second moment of area of a hollow circle, m^4. d outer diameter, h wall thickness (m); h >= d/2
/// is a solid rod.
double hollow_circle_second_moment(double d, double h);

/// E = F L^3 / (48 S I) with slope = F/S (N/m), span L (m), I (m^4).
double three_point_bending_modulus(double slope, double span, double second_moment);

struct ElasticFit {
  double slope = 0.0;          ///< N/m, F/S of the elastic part
  double intercept = 0.0;      ///< N
  double r_squared = 0.0;
  std::size_t first = 0, last = 0;  ///< sample indices of the fitted window (inclusive)
  double elastic_limit_deflection = 0.0;  ///< m: first point past the window deviating > 5 % from the line
  double peak_force = 0.0;     ///< N
};

/// deflection (m, increasing) and force (N). Throws InputError naming `source` if fewer than 8 samples
/// precede the peak or no straight window (R^2 >= 0.98) exists.
ElasticFit fit_elastic_slope(const std::vector<double>& deflection, const std::vector<double>& force,
                             const std::string& source);

}  // namespace plantdem::analysis
