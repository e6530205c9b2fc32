#include "effects/capillary_cohesion.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "solver/error.hpp"

namespace plantdem::effects {

double bridge_volume(const CapillaryCohesionParams& p, double particle_radius) {
  if (!(particle_radius > 0) || !std::isfinite(particle_radius))
    throw InputError("capillary_cohesion", "particle radius must be positive", "pass the soil sphere radius in m");
  if (!(p.porosity > 0 && p.porosity < 1))
    throw InputError("capillary_cohesion.porosity", "must lie in (0, 1)", "give the bed porosity, e.g. 0.4");
  if (!(p.coordination > 0))
    throw InputError("capillary_cohesion.coordination", "must be positive", "give the bridges per particle, e.g. 6");
  if (!(p.saturation >= 0))
    throw InputError("capillary_cohesion.saturation", "must be >= 0", "give the degree of saturation, e.g. 0.1");
  const double particle = 4.0 / 3.0 * std::numbers::pi * std::pow(particle_radius, 3);
  return 2.0 * p.saturation * p.porosity / (1.0 - p.porosity) * particle / p.coordination;
}

double rupture_distance(double volume, double contact_angle) {
  return (1.0 + 0.5 * contact_angle) * std::cbrt(volume);
}

double capillary_force(double r1, double r2, double gap, double volume, double surface_tension,
                       double contact_angle) {
  if (!(r1 > 0) || !(r2 > 0))
    throw InputError("capillary_cohesion", "sphere radii must be positive", "pass both radii in m");
  if (!(volume > 0)) return 0.0;
  if (gap >= rupture_distance(volume, contact_angle)) return 0.0;
  const double r = 2.0 * r1 * r2 / (r1 + r2);
  const double at_contact = 2.0 * std::numbers::pi * r * surface_tension * std::cos(contact_angle);
  if (gap <= 0.0) return at_contact;
  // D / (2 d) with d = (D/2)(-1 + sqrt(1 + 2V/(pi R D^2))): D / (2 d) = 1 / (-1 + sqrt(...)).
  const double root = std::sqrt(1.0 + 2.0 * volume / (std::numbers::pi * r * gap * gap));
  return at_contact / (1.0 + 1.0 / (root - 1.0));
}

}  // namespace plantdem::effects
