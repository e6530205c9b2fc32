#pragma once
// Rotation of a rigid body with a full inertia tensor, by the symplectic splitting of Dullweber,
// Leimkuhler & McLachlan (1997, J. Chem. Phys. 107:5840), the free-rotation step of the NO_SQUISH
// integrator (Miller et al. 2002). The body frame is the principal frame, so the free-body Hamiltonian
// T = sum_k Lb_k^2 / (2 I_k) splits into three terms whose flows are exact rotations about one body
// axis each; the symmetric sequence 3(h/2) 2(h/2) 1(h) 2(h/2) 3(h/2) is second order, time
// reversible and symplectic: |L| and the spatial angular momentum are kept to round-off and the
// energy error stays bounded (no drift). The torque half-kicks of velocity Verlet wrap it.
#include <cmath>

#include "solver/vec.hpp"

namespace plantdem::dem {

/// Exact flow of T_k = Lb_k^2 / (2 I_k) for time h: the body turns by phi = h Lb_k / I_k about its
/// axis k, and the body-frame momentum turns by -phi about the same axis.
inline void rotate_about_body_axis(int k, double h, const Vec3& inertia, Quat& q, Vec3& lb) {
  const double phi = h * lb[k] / inertia[k];
  const double c = std::cos(phi), s = std::sin(phi);
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double la = lb[a], lbb = lb[b];
  lb[a] = c * la + s * lbb;
  lb[b] = -s * la + c * lbb;
  const double ch = std::cos(0.5 * phi), sh = std::sin(0.5 * phi);
  Quat r(ch, 0.0, 0.0, 0.0);
  r.vec()[k] = sh;
  q = q * r;
}

/// One free-rotation step of length h. @param q body-to-space orientation (unit), @param lb angular
/// momentum in the body frame, kg m^2/s, @param inertia principal moments, kg m^2.
inline void free_rotation_step(double h, const Vec3& inertia, Quat& q, Vec3& lb) {
  rotate_about_body_axis(2, 0.5 * h, inertia, q, lb);
  rotate_about_body_axis(1, 0.5 * h, inertia, q, lb);
  rotate_about_body_axis(0, h, inertia, q, lb);
  rotate_about_body_axis(1, 0.5 * h, inertia, q, lb);
  rotate_about_body_axis(2, 0.5 * h, inertia, q, lb);
  q.normalize();  // round-off only: each factor is a unit quaternion
}

}  // namespace plantdem::dem
