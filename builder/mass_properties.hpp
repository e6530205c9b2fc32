#pragma once
// Mass properties of a closed triangle mesh by the divergence theorem (exact for the polyhedron):
// volume, centre of mass and inertia tensor, and the rigid transform to principal axes.
#include <Eigen/Core>

#include "builder/mesh.hpp"

namespace plantdem::builder {

struct MassProperties {
  double volume = 0.0;                                  ///< m^3 (positive for an outward mesh)
  double area = 0.0;                                    ///< m^2
  Eigen::Vector3d center = Eigen::Vector3d::Zero();     ///< centre of mass (uniform density), m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    ///< kg m^2 about `center`, for `density`
  double mass = 0.0;                                    ///< kg
};

/// density in kg/m^3. The mesh must be closed and oriented; a negative volume means inward faces.
MassProperties mass_properties(const TriMesh& mesh, double density);

/// Rotation and translation that put the centre of mass at the origin and the principal axes along
/// x, y, z, ordered so the extent along z is the largest (height) and along x >= along y (length >=
/// width); right-handed. x_body = R (x - center).
struct PrincipalFrame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};
PrincipalFrame principal_frame(const TriMesh& mesh);
TriMesh transformed(const TriMesh& mesh, const PrincipalFrame& frame);

/// Axis-aligned extents (max - min per axis), m.
Eigen::Vector3d extents(const TriMesh& mesh);

}  // namespace plantdem::builder
