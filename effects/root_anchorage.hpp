#pragma once
// Root anchorage: the fibrous roots that run from the corm into the soil, as a bundle of N parallel
// elastic fibres with equal load sharing that break at random strains (a fibre bundle, Daniels 1945).
//
// Rationale.
// - Each root is a linear spring k = E A / L (A = pi d^2 / 4) up to its breaking strain; the breaking
//   strains are two-parameter Weibull with the shape and scale fitted to 45 real maize root tensile tests
//   (analysis/root_data.hpp, Meijer et al. 2024). Linear to break with a strain criterion: the
//   measured strengths are lower than E * strain-at-break because roots yield before they break, and
//   the strain at break is what decides when a root stops carrying load in a displacement-driven pull.
// - Breaking is irreversible: a fibre whose breaking extension has been reached stays broken when the
//   extension falls again. Roots carry no compression (slack below zero extension).
// - Breaking strains are drawn from a seeded 64-bit Mersenne Twister with an explicit inverse-CDF
//   transform (not std::*_distribution, whose algorithms differ between standard libraries), so a seed
//   gives the same roots on every platform.
// - Mean field (Daniels 1945; Pradhan, Hansen & Chakrabarti 2010, Rev. Mod. Phys. 82:499):
//   F(x) = N k x (1 - P(x / L)), P the Weibull CDF of the breaking strain; its maximum is at
//   (x*/L / scale)^shape = 1 / shape.
#include <array>
#include <cstdint>
#include <vector>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 6> kRootAnchorageParams = {{
    {"fibres", "-", 20.0, 1.0, 500.0,
     "number of roots from the corm into the soil (a starting value for calibration, not measured)", true},
    {"modulus", "Pa", 1.51e8, 1.0e7, 1.0e9,
     "root Young's modulus; default: median of 45 maize root tensile tests (analysis/root_data.hpp)"},
    {"diameter", "m", 1.53e-3, 2.0e-4, 5.0e-3, "root diameter; default: median of the same tests"},
    {"length", "m", 0.05, 0.005, 0.3,
     "free length of a root between corm and anchoring soil (a starting value for calibration, not measured)"},
    {"strain_shape", "-", 3.61, 1.0, 20.0, "Weibull shape of the strain at break; default: fit to the same tests"},
    {"strain_scale", "-", 0.154, 0.01, 1.0, "Weibull scale of the strain at break; default: fit to the same tests"},
}};

inline constexpr EffectEntry kRootAnchorage = {
    "root_anchorage",
    "fibrous roots from corm to soil: a bundle of elastic fibres breaking at Weibull-random strains",
    "Daniels (1945), Proc. R. Soc. A 183:405 (fibre bundle, equal load sharing); Pradhan, Hansen & "
    "Chakrabarti (2010), Rev. Mod. Phys. 82:499; root data: Meijer et al. (2024), Plant and Soil",
    kRootAnchorageParams,
    true,
};

struct RootAnchorageParams {
  int fibres = static_cast<int>(param_default(kRootAnchorageParams, "fibres"));  ///< count
  double modulus = param_default(kRootAnchorageParams, "modulus");                ///< Pa
  double diameter = param_default(kRootAnchorageParams, "diameter");              ///< m
  double length = param_default(kRootAnchorageParams, "length");                  ///< m
  double strain_shape = param_default(kRootAnchorageParams, "strain_shape");      ///< -
  double strain_scale = param_default(kRootAnchorageParams, "strain_scale");      ///< -
};

/// Axial stiffness of one root, k = E pi d^2 / (4 L), N/m. InputError for non-positive inputs.
double root_stiffness(const RootAnchorageParams& p);

/// The bundle and its history (which fibres broke).
struct FibreBundle {
  double stiffness = 0.0;                  ///< N/m per fibre
  std::vector<double> breaking_extension;  ///< m, per fibre
  std::vector<unsigned char> broken;       ///< 1 once the fibre's breaking extension was reached
};

/// N fibres with Weibull breaking strains drawn from `seed` (same seed, same bundle).
FibreBundle make_fibre_bundle(const RootAnchorageParams& p, std::uint64_t seed);

struct BundleResponse {
  double force = 0.0;                 ///< N, tension carried by the intact fibres (>= 0)
  std::vector<std::size_t> breaking;  ///< indices of the fibres that broke in this call
  std::size_t intact = 0;             ///< fibres still intact after this call
};

/// Stretches the bundle to `extension` (m; <= 0 is slack): fibres whose breaking extension is
/// reached break (and stay broken); returns the force of the others, k * extension each.
BundleResponse stretch(FibreBundle& bundle, double extension);

/// Daniels' mean-field force N k x (1 - P(x / L)) for a monotonic extension x, N.
double mean_field_force(const RootAnchorageParams& p, double extension);

/// Extension of the mean-field peak force, x* = L scale shape^(-1/shape), m.
double mean_field_peak_extension(const RootAnchorageParams& p);

}  // namespace plantdem::effects
