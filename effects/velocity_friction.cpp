#include "effects/velocity_friction.hpp"

#include <cmath>

#include "solver/error.hpp"

namespace plantdem::effects {

double friction_coefficient(const VelocityFrictionParams& p, double static_friction, double v) {
  if (!(p.stribeck_velocity > 0) || !std::isfinite(p.stribeck_velocity))
    throw InputError("velocity_friction.stribeck_velocity", "must be positive", "give v_c in m/s, e.g. 0.01");
  if (!(p.kinetic_friction >= 0) || !(static_friction >= 0))
    throw InputError("velocity_friction.kinetic_friction", "friction coefficients must be >= 0",
                     "give mu_k and mu_s as non-negative numbers");
  return p.kinetic_friction + (static_friction - p.kinetic_friction) * std::exp(-std::abs(v) / p.stribeck_velocity);
}

}  // namespace plantdem::effects
