#pragma once
// A compact taro-like plant built in code, as a schema-2 Model: the pull's test and benchmark plant,
// and the stand-in for `plantdem build` output wherever a run must not depend on the builder.
//
// Rationale. The pull experiment needs three things from a plant: a rigid corm of the paper's size and
// mass anchored in the soil, a flexible bonded petiole bundle that the plates can grip at 5-10 cm above
// the soil, and bonds that carry the pull from one to the other. This plant has exactly those and no
// more, so a quick pull stays small:
// - mother corm: the paper's measured 64.26 x 64.46 x 83.01 mm, rigid clump of `corm_spheres` spheres
//   stacked along its vertical axis (each sphere's radius is the ellipsoid's section there), mass and
//   inertia of the full ellipsoid at the corm density (paper Table 1) - so the density correction of
//   eqs 9-11 holds by construction;
// - one petiole bundle (the clasped side petioles) as a vertical hollow tube of rings of equal spheres,
//   ring pitch one diameter, alternate rings turned by half a spacing, from inside the corm top to
//   `petiole_top` above the soil; its particles carry the tube's real mass (eq 11) with the tube wall
//   as its real volume;
// - bonds where contact radii (paper eq 17, moisture 88.34 % petiole, 75.42 % corm) overlap:
//   petiole-petiole with the calibrated X1 = 8.15e9 N/m^3, X2 = 1.22e9 Pa; petiole-corm with the same
//   values (an assumption: the paper calibrates no pseudostem-corm bond, and the bench plant came out
//   whole).
// Frame as the builder's (builder/plant.hpp): z up, z = 0 the soil surface. The corm top sits
// `cover` below the surface (paper 2.3.1: ~1 cm of soil over the plant).
#include "solver/model.hpp"

namespace plantdem::pull {

struct CompactPlantSpec {
  double corm_length = 0.06426;   ///< m, x extent (paper 2.1.1)
  double corm_width = 0.06446;    ///< m, y extent
  double corm_height = 0.08301;   ///< m, z extent
  int corm_spheres = 9;           ///< spheres stacked along z (>= 3)
  double cover = 0.010;           ///< m, soil over the corm top
  double petiole_top = 0.13;      ///< m above the soil surface of the top ring's centres
  int ring_spheres = 4;           ///< spheres per ring (>= 3)
  double petiole_radius = 0.005;  ///< m, petiole sphere radius (4-sphere rings: 24 mm tube, paper 22-28 mm)
  double petiole_wall = 0.005;    ///< m, tube wall thickness h (assumption, as the builder's default)
};

/// The plant as a Model: materials corm, petiole, soil, steel (Table 1), Table 2 interactions, organs
/// mother_corm and petiole, particles, one clump, bond kinds and bonds. Throws InputError for a spec
/// out of range.
Model compact_plant(const CompactPlantSpec& spec = {});

}  // namespace plantdem::pull
