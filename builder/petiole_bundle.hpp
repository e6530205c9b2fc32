#pragma once
// Bonded bundles of spheres for the flexible organs (paper 2.1.2): a petiole is a tapered hollow tube,
// the pseudostem a solid cylinder. Both are discretised as stacked rings of equal spheres so the
// section holds several particles (the bending stiffness of a tube comes from its wall, paper eq 2),
// never a single chain.
//
// Rationale.
// - Ring pitch and in-ring spacing are one particle diameter: neighbours touch, and with the moisture
//   contact radius (1.26 R for the petiole, eq 17) every particle's contact radius overlaps its ring
//   neighbours' and at least one particle of each adjacent ring even when the rings are turned against
//   each other by half a spacing (distance sqrt(5) R < 2.52 R). Bonds then form where contact radii overlap.
// - Each ring is turned by a random phase from the recipe's seed (splitmix64 + mt19937_64, drawn in a
//   fixed order): no artificial straight lines of particles along the tube, and the same seed gives the
//   same bundle on every machine (no std:: distribution, whose output is implementation-defined).
// - A wall thicker than two particles gets several layers of rings across it.
// - The real volume (for the density correction, eqs 9-11) is the tube's, integrated along its length,
//   not the spheres'.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

namespace plantdem::builder {

struct BundleSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< m, plant frame
  double radius = 0.0;                               ///< m
};

struct Bundle {
  std::vector<BundleSphere> spheres;
  double volume = 0.0;   ///< m^3, of the real organ (tube wall or solid cylinder)
  double length = 0.0;   ///< m, along the axis
  int rings = 0;         ///< rings (or discs) along the axis
};

/// Deterministic uniform numbers in [0, 1) from a seed, identical on every platform.
class SeededUniform {
 public:
  explicit SeededUniform(std::uint64_t seed);
  double next();

 private:
  std::mt19937_64 engine_;
};

/// A hollow tube from `base` along the unit `axis` for `length` (m). `outer_diameter(z)` gives the outer
/// diameter (m) at height z (m above the soil); `wall` the wall thickness (m); spheres of `radius` (m).
Bundle hollow_tube(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double length,
                   const std::function<double(double)>& outer_diameter, double wall, double radius,
                   SeededUniform& phase);

/// A solid vertical cylinder of `diameter` from `bottom` (centre of its base, m) up to height `top_z`;
/// discs of a centre sphere and concentric rings, one diameter apart.
Bundle solid_cylinder(const Eigen::Vector3d& bottom, double top_z, double diameter, double radius, SeededUniform& phase);

/// Outer diameter of a petiole at height z above the soil: `bands` are the diameters measured at
/// 0-5, 5-10, 10-15, 15-20 cm (paper Figure 1D) times `band_scale` in height; linear between the band
/// centres (2.5, 7.5, 12.5, 17.5 cm), constant below the first and above the last.
double band_diameter(const double (&bands)[4], double z, double band_scale);

}  // namespace plantdem::builder
