#pragma once
// Walls and moving rigid geometries: infinite planes (a trough is five of them), oriented boxes
// (the clamping plates) and rigid triangle meshes (plates from an STL, tessellated floors), each
// translating with prescribed kinematics, optionally with a force servo.
//
// Rationale: a box is handled as one primitive (closest point by clamping in its own frame) rather than
// as twelve triangles, so a sphere touching an edge or a corner gets exactly one contact and no
// double-counted force where two triangles meet. Geometries do not rotate: the paper's plates only
// translate. Sphere-geometry contacts use the same contact laws as sphere-sphere contacts with R* = r
// and m* the mass of the sphere's body (a geometry is infinitely massive). A mesh follows the same
// rule: one contact per sphere, at the closest point over all its triangles (solver/mesh_geometry.hpp
// gives the rationale and its limit at concave corners).
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/mesh_geometry.hpp"
#include "solver/vec.hpp"

namespace plantdem::dem {

enum class GeometryKind : unsigned char { plane, box, mesh };

/// Velocity held from t_start until the next key's t_start.
struct VelocityKey {
  double t_start = 0.0;            ///< s
  Vec3 velocity = Vec3::Zero();    ///< m/s
};

/// Force servo: adds a speed along `direction` that drives the normal force the geometry exerts on the
/// particles towards `target_force` (a proportional controller, as EDEM's and LIGGGHTS' servo walls).
struct Servo {
  Vec3 direction = Vec3::UnitX();  ///< unit vector the geometry pushes along
  double target_force = 0.0;       ///< N, force the geometry exerts along `direction`
  double gain = 0.0;               ///< m/s per N of force error
  double max_speed = 0.0;          ///< m/s, cap of the servo speed
  double t_start = 0.0;            ///< s, servo active from
  double t_end = 1e300;            ///< s, servo active until
};

struct GeometryDef {
  std::string name;                 ///< sensor column prefix
  GeometryKind kind = GeometryKind::plane;
  int material = 0;                 ///< material id
  Vec3 point = Vec3::Zero();        ///< m: a point of the plane, the box centre, or the mesh reference point
  Vec3 normal = Vec3::UnitZ();      ///< plane: unit normal pointing into the particle side
  Mat3 axes = Mat3::Identity();     ///< box: columns are the box's local axes (orthonormal)
  Vec3 half_extents = Vec3::Zero(); ///< box: m, half size along its local axes
  /// mesh: the triangles, vertices relative to `point` (the reference point), so they move with the
  /// geometry's position; shared because it is immutable once built. A mesh geometry without one
  /// touches nothing.
  std::shared_ptr<const TriangleMesh> mesh;
  std::vector<VelocityKey> velocity_profile;  ///< empty: static
  std::optional<Servo> servo;
};

/// The state of one geometry as it moves.
struct Geometry {
  GeometryDef def;
  Vec3 position = Vec3::Zero();  ///< m, current point / centre
  Vec3 velocity = Vec3::Zero();  ///< m/s, current velocity
  Vec3 moved = Vec3::Zero();     ///< m, displacement since the last neighbour build
  Vec3 force = Vec3::Zero();     ///< N, total force the particles exert on the geometry (last step)
  Vec3 torque = Vec3::Zero();    ///< N m, about `position`
};

/// Prescribed velocity at time t, m/s.
inline Vec3 profile_velocity(const std::vector<VelocityKey>& profile, double t) {
  Vec3 v = Vec3::Zero();
  for (const auto& k : profile)
    if (t >= k.t_start) v = k.velocity;
  return v;
}

/// Closest approach of a sphere centre to a geometry.
struct WallGap {
  double distance = 0.0;     ///< m, centre to surface; negative when the centre is inside a box or closed mesh
  Vec3 normal = Vec3::UnitZ();  ///< unit, from the surface towards the centre
};

inline WallGap wall_gap(const Geometry& g, const Vec3& x) {
  WallGap out;
  if (g.def.kind == GeometryKind::mesh) {
    if (!g.def.mesh) {
      out.distance = std::numeric_limits<double>::infinity();
      return out;
    }
    const TriangleMesh::Gap m = g.def.mesh->gap(x - g.position);
    out.distance = m.distance;
    out.normal = m.normal;
    return out;
  }
  if (g.def.kind == GeometryKind::plane) {
    out.normal = g.def.normal;
    out.distance = (x - g.position).dot(g.def.normal);
    return out;
  }
  const Mat3& a = g.def.axes;
  const Vec3 y = a.transpose() * (x - g.position);
  const Vec3& h = g.def.half_extents;
  const Vec3 c = y.cwiseMax(-h).cwiseMin(h);
  const Vec3 d = y - c;
  const double d2 = d.squaredNorm();
  if (d2 > 0.0) {
    const double dist = std::sqrt(d2);
    out.distance = dist;
    out.normal = a * (d / dist);
    return out;
  }
  // Centre inside the box: push out through the nearest face.
  int axis = 0;
  double best = 1e300;
  for (int k = 0; k < 3; ++k) {
    const double depth = h[k] - std::abs(y[k]);
    if (depth < best) {
      best = depth;
      axis = k;
    }
  }
  out.distance = -best;
  out.normal = a.col(axis) * (y[axis] >= 0.0 ? 1.0 : -1.0);
  return out;
}

}  // namespace plantdem::dem
