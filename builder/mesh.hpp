#pragma once
// The triangle mesh every builder stage passes along: plain Eigen arrays, SI units (metres).
#include <Eigen/Core>

namespace plantdem::builder {

/// #V by 3 vertex positions (m) and #F by 3 vertex indices, counter-clockwise seen from outside once
/// the mesh is cleaned. A point cloud is a TriMesh with no faces.
struct TriMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  bool is_point_cloud() const { return F.rows() == 0; }
};

}  // namespace plantdem::builder
