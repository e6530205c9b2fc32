#include "analysis/modulus.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "solver/error.hpp"

namespace plantdem::analysis {

double hollow_circle_second_moment(double d, double h) {
  const double inner = std::max(0.0, d - 2.0 * h);
  return std::numbers::pi * (std::pow(d, 4) - std::pow(inner, 4)) / 64.0;
}

double three_point_bending_modulus(double slope, double span, double second_moment) {
  return slope * span * span * span / (48.0 * second_moment);
}

namespace {

struct Line {
  double slope, intercept, r2;
};

Line fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t a, std::size_t b) {
  const double n = static_cast<double>(b - a + 1);
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = a; i <= b; ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  }
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  const double slope = vx > 0 ? cxy / vx : 0.0;
  const double r2 = (vx > 0 && vy > 0) ? cxy * cxy / (vx * vy) : 0.0;
  return {slope, (sy - slope * sx) / n, r2};
}

}  // namespace

ElasticFit fit_elastic_slope(const std::vector<double>& deflection, const std::vector<double>& force,
                             const std::string& source) {
  if (deflection.size() != force.size())
    throw InputError(source, "deflection and force columns differ in length", "give one force per deflection");
  const auto peak_it = std::max_element(force.begin(), force.end());
  const std::size_t peak = static_cast<std::size_t>(peak_it - force.begin());
  if (peak + 1 < 8)
    throw InputError(source, "only " + std::to_string(peak + 1) + " samples before the peak load",
                     "record the curve at a higher sample rate (the paper used 50 Hz at 60 mm/min)");
  for (std::size_t i = 1; i <= peak; ++i)
    if (!(deflection[i] >= deflection[i - 1]))
      throw InputError(source, "deflection decreases at sample " + std::to_string(i + 1) + " before the peak",
                       "give the loading branch with deflection increasing");
  // Window: a fifth of the pre-peak samples, at least 5, so noise averages out but curvature shows.
  const std::size_t w = std::max<std::size_t>(5, (peak + 1) / 5);
  ElasticFit best;
  best.slope = -INFINITY;
  for (std::size_t a = 0; a + w - 1 <= peak; ++a) {
    const Line l = fit_line(deflection, force, a, a + w - 1);
    if (l.r2 >= 0.98 && l.slope > best.slope) {
      best.slope = l.slope, best.intercept = l.intercept, best.r_squared = l.r2;
      best.first = a, best.last = a + w - 1;
    }
  }
  if (!std::isfinite(best.slope) || best.slope <= 0)
    throw InputError(source, "no straight rising part (R^2 >= 0.98) before the peak load",
                     "check the deflection and force columns and their units");
  best.peak_force = *peak_it;
  best.elastic_limit_deflection = deflection[peak];
  for (std::size_t i = best.last + 1; i <= peak; ++i) {
    const double line = best.slope * deflection[i] + best.intercept;
    if (std::abs(force[i] - line) > 0.05 * std::abs(line)) {
      best.elastic_limit_deflection = deflection[i];
      break;
    }
  }
  return best;
}

}  // namespace plantdem::analysis
