#pragma once
// Capillary cohesion of moist soil: a pendular liquid bridge between two soil spheres.
//
// Rationale.
// - Bridge volume from the moisture state (pendular regime): the water per particle is
//   S n / (1 - n) times its volume (saturation S, porosity n); each bridge joins two particles and a
//   particle has Z bridges, so V = 2 S n / (1 - n) (4/3 pi r^3) / Z.
// - Force (Rabinovich et al. 2005, Langmuir 21:10992, the leading term of their eq for two spheres at
//   separation D with a fixed bridge volume, the filling-angle term neglected as small):
//   F = 2 pi R gamma cos(theta) / (1 + D / (2 d)),  d = (D / 2) (-1 + sqrt(1 + 2 V / (pi R D^2))),
//   R = 2 R1 R2 / (R1 + R2); at contact F = 2 pi R gamma cos(theta). It agrees with the fit of
//   Willett et al. (2000), Langmuir 16:9396, for equal spheres, F / (2 pi R gamma cos theta) =
//   1 / (1 + 2.1 s + 10 s^2) with s = (D / 2) sqrt(R / V), to a few per cent over s <= 0.3
//   (tests/validation/test_effects.cpp).
// - Rupture distance (Lian, Thornton & Adams 1993, J. Colloid Interface Sci. 161:138):
//   D_rup = (1 + theta / 2) V^(1/3), theta in radians. Beyond it the bridge is gone and the force zero.
#include <array>

#include "effects/effect_param.hpp"

namespace plantdem::effects {

inline constexpr std::array<EffectParam, 5> kCapillaryCohesionParams = {{
    {"saturation", "-", 0.1, 0.0, 0.3,
     "degree of saturation of the pores; up to about 0.3 the water sits in pendular bridges"},
    {"porosity", "-", 0.4, 0.25, 0.6, "porosity of the soil bed (random packing of spheres: about 0.36-0.44)"},
    {"coordination", "-", 6.0, 3.0, 12.0, "bridges per particle (contacts of a loose random packing: about 6)"},
    {"surface_tension", "N/m", 0.0728, 0.02, 0.08, "surface tension of the pore water; default: water at 20 C"},
    {"contact_angle", "rad", 0.0, 0.0, 1.4, "wetting angle of water on the grains; default: clean silica (0)"},
}};

inline constexpr EffectEntry kCapillaryCohesion = {
    "capillary_cohesion",
    "liquid bridges between moist soil spheres: attraction from the moisture content, rupture at a distance",
    "Rabinovich et al. (2005), Langmuir 21:10992 (closed-form force); Willett et al. (2000), Langmuir "
    "16:9396 (check); Lian, Thornton & Adams (1993), J. Colloid Interface Sci. 161:138 (rupture distance)",
    kCapillaryCohesionParams,
};

struct CapillaryCohesionParams {
  double saturation = param_default(kCapillaryCohesionParams, "saturation");            ///< -
  double porosity = param_default(kCapillaryCohesionParams, "porosity");                ///< -
  double coordination = param_default(kCapillaryCohesionParams, "coordination");        ///< -
  double surface_tension = param_default(kCapillaryCohesionParams, "surface_tension");  ///< N/m
  double contact_angle = param_default(kCapillaryCohesionParams, "contact_angle");      ///< rad
};

/// Liquid volume of one bridge between particles of radius `particle_radius` (m), m^3.
double bridge_volume(const CapillaryCohesionParams& p, double particle_radius);

/// Rupture distance (1 + theta / 2) V^(1/3), m.
double rupture_distance(double volume, double contact_angle);

/// Attractive bridge force (N, >= 0) between spheres of radii r1, r2 (m) at surface separation `gap`
/// (m; <= 0 counts as contact), bridge volume `volume` (m^3); 0 at or beyond the rupture distance.
double capillary_force(double r1, double r2, double gap, double volume, double surface_tension,
                       double contact_angle);

}  // namespace plantdem::effects
