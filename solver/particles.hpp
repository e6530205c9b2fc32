#pragma once
// Particle and rigid-body storage as structures of arrays: each per-particle quantity is one contiguous
// array, so the force loop streams only what it reads (positions, velocities, radii) and the
// integrator only what it updates. Index i is the same particle in every array.
#include <cstdint>
#include <vector>

#include "solver/vec.hpp"

namespace plantdem::dem {

enum class Motion : unsigned char {
  free,        ///< integrated from its forces
  prescribed,  ///< moves with its set velocity and angular velocity; forces are only measured
};

/// Spheres: free spheres and the member spheres of clumps (body >= 0).
struct Particles {
  std::vector<Vec3> x;       ///< m, centre
  std::vector<Vec3> v;       ///< m/s
  std::vector<Vec3> w;       ///< rad/s
  std::vector<Vec3> f;       ///< N, total force of the last force pass (contacts, bonds, gravity, external)
  std::vector<Vec3> t;       ///< N m, total torque about the centre
  std::vector<Vec3> f_ext;   ///< N, constant external force (user load)
  std::vector<double> r;     ///< m, radius
  std::vector<double> rc;    ///< m, contact (bond) radius: bonds form where contact radii overlap
  std::vector<double> m;     ///< kg, own mass (of the sphere)
  std::vector<double> m_contact;  ///< kg, mass entering m* (the whole clump's for a member sphere)
  std::vector<double> inv_m;      ///< 1/kg (0 for prescribed)
  std::vector<double> inv_i;      ///< 1/(kg m^2), 1 / (2/5 m r^2) (0 for prescribed)
  std::vector<int> material;      ///< material id
  std::vector<int> body;          ///< clump index, -1 for a free sphere
  std::vector<Motion> motion;

  int size() const { return static_cast<int>(x.size()); }
};

/// Rigid multi-sphere bodies (clumps). Orientation maps the principal body frame to space.
struct Bodies {
  std::vector<Vec3> x;        ///< m, centre of mass
  std::vector<Vec3> v;        ///< m/s
  std::vector<Vec3> l;        ///< kg m^2/s, angular momentum in space
  std::vector<Quat> q;        ///< unit, body (principal) frame to space
  std::vector<Vec3> inertia;  ///< kg m^2, principal moments
  std::vector<double> m;      ///< kg
  std::vector<Vec3> f;        ///< N, total force of the last force pass
  std::vector<Vec3> t;        ///< N m, total torque about the centre of mass
  std::vector<int> member_start;   ///< size()+1 offsets into members
  std::vector<int> members;        ///< particle indices
  std::vector<Vec3> member_offset; ///< m, member centre in the principal body frame

  int size() const { return static_cast<int>(x.size()); }
  /// rad/s, angular velocity in space.
  Vec3 omega(int b) const {
    const Mat3 r = q[b].toRotationMatrix();
    return r * (r.transpose() * l[b]).cwiseQuotient(inertia[b]);
  }
};

}  // namespace plantdem::dem
