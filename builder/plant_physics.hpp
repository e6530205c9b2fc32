#pragma once
// The two closed-form relations of the plant assembly (paper section 2.1.3), as pure functions that a
// unit test can check against hand-computed values.
//
// Contact (bond) radius from moisture, paper eqs 15-17. The moisture is a water film around the particle:
// w = (4/3 pi R_B^3 - 4/3 pi R_i^3) rho_w / (4/3 pi R_i^3 rho_m), solved for R_B:
//     R_B = R_i ((rho_w + w rho_m) / rho_w)^(1/3)
// (the printed eq 17 lost the factor R_i, restored here: R_B is a length). w is a fraction (0.8834,
// not 88.34).
//
// Density correction, paper eqs 9-11: k filling spheres of volume V_s must carry the mass of the real
// organ of volume V and bulk density rho_bulk, so their density is rho = V rho_bulk / (k V_s). With
// spheres of different sizes k V_s is the summed sphere volume.
#include <cmath>

namespace plantdem::builder {

inline constexpr double kWaterDensity = 1000.0;  ///< kg/m^3, rho_w of eq 17 (water near 4-20 C)

/// Paper eq 17 with R_i restored. radius in m, moisture a fraction in [0, 1], densities kg/m^3 -> m.
inline double contact_radius(double radius, double moisture, double material_density,
                             double water_density = kWaterDensity) {
  return radius * std::cbrt((water_density + moisture * material_density) / water_density);
}

/// Paper eq 11. volume m^3, bulk density kg/m^3, summed sphere volume m^3 -> kg/m^3.
inline double corrected_density(double volume, double bulk_density, double sphere_volume_sum) {
  return volume * bulk_density / sphere_volume_sum;
}

/// Volume of a sphere, m^3 (paper eq 10).
inline double sphere_volume(double radius) { return 4.0 / 3.0 * M_PI * radius * radius * radius; }

}  // namespace plantdem::builder
