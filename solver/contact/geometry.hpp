#pragma once
// What a contact kernel needs to know about one contact, computed by the caller from the two bodies.
// Sign convention used everywhere in the engine: the normal n points from body j to body i, forces are
// those acting on i, and the relative velocity is v_i - v_j at the contact point, so vn = v_rel . n is
// negative while the bodies approach.
#include <cmath>

#include "solver/vec.hpp"

namespace plantdem::dem {

struct ContactGeometry {
  double overlap = 0.0;  ///< m, r_i + r_j - |x_i - x_j| (sphere-sphere) or r - distance (wall); > 0 in compression
  double r_eff = 0.0;    ///< R*, m (1/R* = 1/R1 + 1/R2; the sphere radius against a wall)
  double m_eff = 0.0;    ///< m*, kg (1/m* = 1/m1 + 1/m2; the body mass against a wall)
  double vn = 0.0;       ///< m/s, normal relative velocity, negative when approaching
};

/// Per-contact history kept from step to step (reset when the contact ends).
struct ContactHistory {
  Vec3 xi = Vec3::Zero();    ///< m, tangential spring displacement (Mindlin), in the tangent plane
  double jkr_a = 0.0;        ///< m, last JKR contact radius (warm start of its inversion)
  /// m, the overlap at which the normal force is zero (Yade's "unloaded penetration"): a pair bonded
  /// where it was placed overlapping starts its contact there (BondStart::placed). It falls to the least
  /// overlap since, so it is 0 once the spheres have parted. A float keeps the record at 40 bytes.
  float rest_overlap = 0.0f;
  unsigned char active = 0;  ///< 1 while the contact holds (JKR holds it beyond touching)
};

/// Turns a tangential history vector into the plane normal to n, keeping its length (the contact
/// frame rotates between steps; Luding 2008, "Cohesive, frictional powders", sec. 2.2.3).
/// The length is restored by sqrt(1 + q), q = (v.n)^2 / |v - (v.n) n|^2 (the two lengths squared differ
/// by (v.n)^2). Between two steps the frame turns by well under a milliradian, so q is below 1e-6; below
/// 1e-5 the series 1 + q/2 - q^2/8 is exact to within q^3 / 16 < 1e-16, the rounding of a double: no
/// square root for every contact and bond in every step. A larger q takes the square root.
inline void turn_into_plane(Vec3& v, const Vec3& n) {
  const double c = v.dot(n);
  if (c == 0.0) return;
  v -= c * n;
  const double now2 = v.squaredNorm();
  if (!(now2 > 0.0)) return;
  const double q = c * c / now2;
  v *= q < 1e-5 ? 1.0 + q * (0.5 - 0.125 * q) : std::sqrt(1.0 + q);
}

}  // namespace plantdem::dem
