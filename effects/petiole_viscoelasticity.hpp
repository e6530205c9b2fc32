#pragma once
// Petiole viscoelasticity: the clamped petiole relaxes. The bond spring k0 (instantaneous stiffness,
// N/m) is split into a standard linear solid (Zener 1948): an equilibrium spring r k0 in parallel with a
// Maxwell arm (spring (1 - r) k0, dashpot (1 - r) k0 tau). Under a strain held from t = 0,
// F(t) = F0 (E_inf + (E0 - E_inf) exp(-t / tau)) / E0 with E_inf / E0 = r.
//
// Rationale: the Maxwell-arm force obeys dF_m/dt = k_m dx/dt - F_m / tau. For an extension that is
// linear within a step (the solver's displacements are), the update
//   F_m(t + h) = F_m(t) exp(-h / tau) + k_m (dx / h) tau (1 - exp(-h / tau))
// is exact, so the kernel is unconditionally stable and relaxes exactly at any time step.
#include <array>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 2> kPetioleViscoelasticityParams = {{
    {"relaxed_ratio", "-", 1.0, 0.05, 1.0,
     "E_inf / E0, the fraction of the stiffness left after full relaxation; default 1 (no relaxation "
     "until calibrated)"},
    {"relaxation_time", "s", 1.0, 0.01, 100.0,
     "relaxation time tau of the Maxwell arm; default 1 s, the time scale of a pull"},
}};

inline constexpr EffectEntry kPetioleViscoelasticity = {
    "petiole_viscoelasticity",
    "relaxation of the clamped petiole: a Maxwell arm in parallel with the bond spring (standard linear solid)",
    "Zener (1948), Elasticity and Anelasticity of Metals (standard linear solid); Maxwell (1867), "
    "Phil. Trans. R. Soc. 157:49",
    kPetioleViscoelasticityParams,
};

struct PetioleViscoelasticityParams {
  double relaxed_ratio = param_default(kPetioleViscoelasticityParams, "relaxed_ratio");      ///< -
  double relaxation_time = param_default(kPetioleViscoelasticityParams, "relaxation_time");  ///< s
};

/// Per-bond history: the force in the Maxwell arm, N.
struct MaxwellState {
  double arm_force = 0.0;
};

/// Advances the element from extension x0 to x1 (m) over `dt` (s; 0 is an instantaneous step) for a
/// bond of instantaneous stiffness `k0` (N/m); returns the total force k_inf x1 + F_m, N.
double viscoelastic_step(const PetioleViscoelasticityParams& p, double k0, MaxwellState& state, double x0,
                         double x1, double dt);

/// Closed form of the held-strain relaxation F(t) / F0 = (E_inf + (E0 - E_inf) exp(-t / tau)) / E0.
double relaxation_fraction(const PetioleViscoelasticityParams& p, double t);

}  // namespace plantdem::effects
