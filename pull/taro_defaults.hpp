#pragma once
// The paper's soil and contact numbers that a pull needs beyond the plant model (paper Tables 1-2,
// the calibrated set of 3.1.2 with X5 read as below), in one place with their sources.
//
// Rationale: a schema-2 plant model carries its own materials and Table 2 interactions (the builder
// writes corm, petiole, soil and steel); a model that lacks soil or steel, or a pair of them, gets the
// paper's values from here, and the run's provenance says so. The soil-plant bond (X3, X4) and the soil
// surface energy (X5) are not plant properties: they belong to the experiment and live here.
//
// X5 (soil surface energy). The paper prints X5 = 4.15e6 "J/m^3" (Table 5 column "X5/x10^6", Table 3
// range 1e5-1e7 "x10^5 J/m^3"). Read as a JKR surface energy in J/m^2 that number is unphysical: the
// zero-load JKR contact radius of two 4 mm soil spheres would be ~18 mm, larger than the spheres, and
// the pull-off force ~8e4 N per contact. EDEM's JKR input is J/m^2 and calibrated soils sit at a few
// J/m^2; Table 5's X5 column (2.0-6.0) is in that range without its "x10^6". We therefore read the
// printed value x 1e-6 as EDEM's surface energy: gamma_EDEM = 4.15 J/m^2. EDEM's pull-off is
// (3/2) pi gamma_EDEM R*, while the engine's convention (solver/materials.hpp) has pull-off
// 3 pi gamma R*, so the engine gets gamma = gamma_EDEM / 2 = 2.075 J/m^2, which keeps EDEM's pull-off
// force. A cross-check with LIGGGHTS' sjkr reading (X5 as a cohesion energy density in J/m^3 times the
// contact area of a 4 mm sphere resting under its neighbours' weight) gives a pull-off of the same order
// (~0.1 N), which is why this reading, and not X5 as printed, is the default.
#include <string>
#include <vector>

#include "solver/model.hpp"

namespace plantdem::pull {

/// X3, N/m^3: corm-soil (and petiole-soil) bond normal and tangential stiffness (paper 3.1.2).
inline constexpr double kSoilBondStiffness = 6.65e6;
/// X4, Pa: corm-soil (and petiole-soil) bond normal and tangential critical stress (paper 3.1.2).
inline constexpr double kSoilBondStrength = 1.18e5;
/// X5 as printed in the paper (its unit written J/m^3); see the file comment for its reading.
inline constexpr double kX5Printed = 4.15e6;
/// gamma, J/m^2, in the engine's JKR convention (pull-off 3 pi gamma R*): X5 x 1e-6 / 2.
inline constexpr double kSoilSurfaceEnergy = kX5Printed * 1e-6 / 2.0;
/// Soil moisture content, fraction (paper 2.2.2: 21.05 %); sets the soil contact radius (eq 17).
inline constexpr double kSoilMoisture = 0.2105;
/// kg/m^3, rho_w of eq 17.
inline constexpr double kWaterDensity = 1000.0;

/// Paper Table 1: "soil" and "steel" (the device).
Material paper_soil_material();
Material paper_steel_material();
/// Paper Table 2: restitution, static and rolling friction of every pair among corm, petiole, soil,
/// steel (the "pseudostem-corm" row is used for corm-petiole).
std::vector<Interaction> paper_interactions();

/// Paper eq 17 with the radius R_i restored (docs/model-format.md): R_B = R ((rho_w + w rho_m) / rho_w)^(1/3), m.
double moisture_contact_radius(double radius, double moisture, double material_density);

}  // namespace plantdem::pull
