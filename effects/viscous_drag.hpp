#pragma once
// Rate-dependent soil resistance on the corm: a drag opposing the corm's velocity relative to the bed,
// F = -c |v|^(n-1) v (n = 1: linear viscous drag F = -c v; n < 1 shear-thinning, n > 1 thickening, the
// rate term of a Herschel-Bulkley material). It adds the part of the soil's resistance that grows with
// pull speed, which a rate-independent contact model lacks.
#include <array>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 2> kViscousDragParams = {{
    {"coefficient", "N (s/m)^n", 0.0, 0.0, 200.0,
     "drag coefficient c; default 0 (no drag until calibrated); the bound gives 100 N at 0.5 m/s for n = 1"},
    {"exponent", "-", 1.0, 0.1, 2.0, "rate exponent n; 1 is linear viscous drag"},
}};

inline constexpr EffectEntry kViscousDrag = {
    "viscous_drag",
    "rate-dependent soil resistance on the corm: F = -c |v|^(n-1) v",
    "linear viscous (Stokes-type) drag; power-law rate term of Herschel & Bulkley (1926), Kolloid-Z. 39:291",
    kViscousDragParams,
};

struct ViscousDragParams {
  double coefficient = param_default(kViscousDragParams, "coefficient");  ///< N (s/m)^n
  double exponent = param_default(kViscousDragParams, "exponent");        ///< -
};

/// Drag force along one axis (N) for the velocity `v` (m/s) of the corm relative to the bed.
double drag_force(const ViscousDragParams& p, double v);

}  // namespace plantdem::effects
