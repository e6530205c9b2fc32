#pragma once
// Analytic test meshes for the mass-property and sphere-filling tests: closed, outward, in metres.
// Orientation is fixed per face against the body's centre (every fixture is star-shaped about it),
// so the fixtures do not rely on hand-ordered vertex lists.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "builder/mesh.hpp"

namespace plantdem::test {

/// Orient every face so its normal points away from `center` (valid for star-shaped meshes).
inline void orient_outward(builder::TriMesh& m, const Eigen::Vector3d& center) {
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)).transpose();
    const Eigen::Vector3d b = m.V.row(m.F(f, 1)).transpose();
    const Eigen::Vector3d c = m.V.row(m.F(f, 2)).transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot((a + b + c) / 3.0 - center) < 0.0) std::swap(m.F(f, 1), m.F(f, 2));
  }
}

/// UV ellipsoid centred at the origin with semi-axes (a, b, c) along x, y, z: `rings` latitude bands,
/// `segments` longitude segments, one vertex at each pole. Vertices lie on the surface, so the mesh is
/// inscribed and its volume falls short of 4/3 pi a b c by O((pi / rings)^2).
inline builder::TriMesh uv_ellipsoid(double a, double b, double c, int rings, int segments) {
  const int nv = 2 + (rings - 1) * segments;
  builder::TriMesh m;
  m.V.resize(nv, 3);
  m.V.row(0) << 0.0, 0.0, c;
  m.V.row(nv - 1) << 0.0, 0.0, -c;
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      m.V.row(1 + (i - 1) * segments + j) << a * std::sin(theta) * std::cos(phi),
          b * std::sin(theta) * std::sin(phi), c * std::cos(theta);
    }
  }
  const auto ring_vertex = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  m.F.resize(2 * segments * (rings - 1), 3);
  int f = 0;
  for (int j = 0; j < segments; ++j) {
    m.F.row(f++) << 0, ring_vertex(1, j), ring_vertex(1, j + 1);
    m.F.row(f++) << nv - 1, ring_vertex(rings - 1, j + 1), ring_vertex(rings - 1, j);
  }
  for (int i = 1; i < rings - 1; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.F.row(f++) << ring_vertex(i, j), ring_vertex(i + 1, j), ring_vertex(i + 1, j + 1);
      m.F.row(f++) << ring_vertex(i, j), ring_vertex(i + 1, j + 1), ring_vertex(i, j + 1);
    }
  }
  orient_outward(m, Eigen::Vector3d::Zero());
  return m;
}

/// Axis-aligned box [lo, hi]: 8 vertices, 12 triangles.
inline builder::TriMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  builder::TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  // Two triangles per face, vertex bits: x = 1, y = 2, z = 4.
  m.F.resize(12, 3);
  m.F << 0, 1, 3, 0, 3, 2,  // z = lo
      4, 5, 7, 4, 7, 6,     // z = hi
      0, 1, 5, 0, 5, 4,     // y = lo
      2, 3, 7, 2, 7, 6,     // y = hi
      0, 2, 6, 0, 6, 4,     // x = lo
      1, 3, 7, 1, 7, 5;     // x = hi
  orient_outward(m, 0.5 * (lo + hi));
  return m;
}

/// A fixed, non-trivial rotation (about a skew axis) for frame-invariance tests.
inline Eigen::Matrix3d skew_rotation() {
  return Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
}

/// Apply x -> Q x + t to every vertex; a rotation keeps the faces' orientation.
inline builder::TriMesh rigidly_moved(const builder::TriMesh& m, const Eigen::Matrix3d& Q,
                                      const Eigen::Vector3d& t) {
  builder::TriMesh out = m;
  out.V = (m.V * Q.transpose()).rowwise() + t.transpose();
  return out;
}

}  // namespace plantdem::test
