#pragma once
// Point-triangle closest point and the small box helpers a triangle mesh query needs. Pure functions:
// a unit test calls them with hand-computed values.
//
// The closest point follows Ericson, Real-Time Collision Detection (2005), sec. 5.1.5
// (ClosestPtPointTriangle): the Voronoi regions of the three vertices and the three edges are tested
// with dot products before the face, so every query point lands in exactly one region and the answer
// is continuous across region boundaries (a point above a shared edge gets the same closest point
// from both triangles).
#include <algorithm>
#include <cmath>

#include "solver/vec.hpp"

namespace plantdem::dem {

/// Voronoi region of a triangle (a, b, c) in which the closest point lies. Edges are numbered
/// 0 = ab, 1 = bc, 2 = ca.
enum class TriangleRegion : unsigned char { vertex_a, vertex_b, vertex_c, edge_ab, edge_bc, edge_ca, face };

struct TriangleClosest {
  Vec3 point = Vec3::Zero();  ///< m, closest point of the triangle to the query point
  TriangleRegion region = TriangleRegion::face;
};

/// Closest point of the triangle (a, b, c) to p (Ericson 5.1.5). The triangle must not be degenerate.
inline TriangleClosest closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  using R = TriangleRegion;
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, R::vertex_a};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, R::vertex_b};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + (d1 / (d1 - d3)) * ab, R::edge_ab};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, R::vertex_c};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + (d2 / (d2 - d6)) * ac, R::edge_ca};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), R::edge_bc};
  const double denom = 1.0 / (va + vb + vc);
  return {a + (vb * denom) * ab + (vc * denom) * ac, R::face};
}

/// Unit normal of (a, b, c) by the right-hand rule (counter-clockwise seen from the side it points to).
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a).normalized(); }

/// True when the triangle has (numerically) no area: twice its area below 1e-10 of its longest edge
/// squared, i.e. collinear or coincident corners. Scale-free, so it does not depend on the unit.
inline bool triangle_degenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  const double twice_area = (b - a).cross(c - a).norm();
  return !(l2 > 0.0) || !(twice_area > 1e-10 * l2);
}

/// Squared distance from p to the axis-aligned box [lo, hi] (0 inside), m^2.
inline double box_distance_squared(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace plantdem::dem
