#pragma once
// Where the plates grip the petiole: the petiole section inside the plate band, found on the plant model
// before anything is planted, in the plant frame (z = 0 the soil surface).
//
// Rationale.
// - The band is every plant particle reaching into the plates' height range; of those, the ones within
//   half the plate width (plus their radius) of the band's mean y are the section the plates face. Its
//   x extent places the plates (`gap` clear on each side) and bounds how far they may close (a tenth of
//   it: closer than that, they have closed past the petiole); its members are the velocity monitors of
//   V_plant (paper Figure 8) and the clamp the effects act on.
// - The reachable clamp force is the smaller side's sum of Hertz forces of the spheres facing a plate
//   (within one radius of the outermost) at an overlap of kReachOverlap of their radius, the law's
//   small-strain range: a fixed clamp force above it is refused before the pull runs.
#include <vector>

#include "pull/protocol.hpp"

namespace plantdem::pull {

/// Overlap / radius at which the clamp force counts as unreachable.
constexpr double kReachOverlap = 0.10;

struct ClampSite {
  std::vector<int> band;                    ///< model particles in the plate band, within the plate width
  double xmin = 0.0, xmax = 0.0, yc = 0.0;  ///< m, the section's x extent and the band's mean y
  double reachable = 0.0;                   ///< N, smaller side's Hertz force at kReachOverlap
  double top = -1e300;                      ///< m, highest plant point
};

/// The clamp site of the plates `p` on plant `m`; an empty band when the plates are above the petioles.
ClampSite clamp_site(const Model& m, const PlateSpec& p);

}  // namespace plantdem::pull
