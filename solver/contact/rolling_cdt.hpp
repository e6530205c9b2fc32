#pragma once
// Rolling friction, constant directional torque (EDEM theory manual "rolling friction" model,
// Zhou et al. 1999 type A): T_i = -mu_r Fn R_i w / |w|, with w the relative angular velocity of the two
// bodies (w_i - w_j; for a wall, the sphere's own w). The torque has constant magnitude and flips
// with w, so a body at rest in rotation chatters at amplitude T dt / I: the model's known limit, kept
// here because it is the law the paper calibrated.
#include <cmath>

#include "solver/vec.hpp"

namespace plantdem::dem {

/// @param mu_r    rolling friction coefficient, non-dimensional
/// @param load    normal load, N (>= 0)
/// @param radius  R_i, m: distance from the body's centre to the contact point
/// @param w_rel   relative angular velocity of body i, rad/s
/// @return torque on body i, N m
inline Vec3 rolling_cdt_torque(double mu_r, double load, double radius, const Vec3& w_rel) {
  const double w = w_rel.norm();
  if (w < 1e-30 || mu_r == 0.0) return Vec3::Zero();
  return (-mu_r * load * radius / w) * w_rel;
}

/// Both torques of a sphere-sphere contact with one norm: T_i = R_i u and T_j = -R_j u with
/// u = -mu_r Fn w_rel / |w_rel| (w_rel = w_i - w_j).
inline void rolling_cdt_pair(double mu_r, double load, double r_i, double r_j, const Vec3& w_rel, Vec3& t_i,
                             Vec3& t_j) {
  const double w = w_rel.norm();
  if (w < 1e-30 || mu_r == 0.0) return;
  const Vec3 u = (-mu_r * load / w) * w_rel;
  t_i += r_i * u;
  t_j -= r_j * u;
}

}  // namespace plantdem::dem
