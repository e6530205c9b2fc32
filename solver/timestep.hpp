#pragma once
// Rayleigh time step (EDEM theory manual; Li, Xu & Thornton 2005): the time a Rayleigh surface wave
// needs to cross a sphere, T_R = pi R sqrt(rho / G) / (0.1631 v + 0.8766), G = E / (2 (1 + v)).
// The paper ran at 4.6 % of T_R of the smallest particle.
#include <cmath>

namespace plantdem::dem {

inline constexpr double kDefaultRayleighFraction = 0.046;

/// @param radius m, @param density kg/m^3, @param youngs Pa, @param poisson non-dimensional. @return s
inline double rayleigh_time_step(double radius, double density, double youngs, double poisson) {
  const double g = youngs / (2.0 * (1.0 + poisson));
  return M_PI * radius * std::sqrt(density / g) / (0.1631 * poisson + 0.8766);
}

}  // namespace plantdem::dem
