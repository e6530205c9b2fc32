#pragma once
// Velocity-dependent plate-petiole friction (Stribeck-type): the friction coefficient falls from its
// static value mu_s at rest to the kinetic value mu_k with sliding speed,
//   mu(v) = mu_k + (mu_s - mu_k) exp(-|v| / v_c).
// mu_s is the model's own plate-petiole static friction (petiole_steel in the recipe, paper value
// 0.6135); the effect adds mu_k and v_c. With mu_k = mu_s it changes nothing.
#include <array>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 2> kVelocityFrictionParams = {{
    {"kinetic_friction", "-", 0.6135, 0.05, 1.0,
     "kinetic friction coefficient mu_k; default: the paper's petiole-steel static friction (no velocity "
     "dependence until calibrated)"},
    {"stribeck_velocity", "m/s", 0.01, 1.0e-4, 1.0,
     "Stribeck velocity v_c over which mu falls from mu_s to mu_k; default 0.01 m/s, below the pull speeds"},
}};

inline constexpr EffectEntry kVelocityFriction = {
    "velocity_friction",
    "plate-petiole friction falling with sliding speed: mu(v) = mu_k + (mu_s - mu_k) exp(-|v|/v_c)",
    "Stribeck (1902), Z. VDI 46:1341; exponential form as in Armstrong-Helouvry, Dupont & Canudas de Wit "
    "(1994), Automatica 30:1083",
    kVelocityFrictionParams,
};

struct VelocityFrictionParams {
  double kinetic_friction = param_default(kVelocityFrictionParams, "kinetic_friction");    ///< -
  double stribeck_velocity = param_default(kVelocityFrictionParams, "stribeck_velocity");  ///< m/s
};

/// Friction coefficient at sliding speed `v` (m/s, either sign) given the static coefficient mu_s.
double friction_coefficient(const VelocityFrictionParams& p, double static_friction, double v);

}  // namespace plantdem::effects
