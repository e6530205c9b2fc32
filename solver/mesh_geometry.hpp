#pragma once
// Rigid triangle meshes as DEM geometries (clamping plates from an STL, tessellated floors).
//
// Rationale.
// - Frame: the vertices are stored relative to the geometry's reference point, so the geometry moves by
//   changing its position only; nothing is rebuilt as it translates (geometries do not rotate).
// - One contact per sphere per mesh: the gap is the distance to the closest point over ALL triangles
//   (Ericson, Real-Time Collision Detection, sec. 5.1.5, per triangle), not a contact per touched
//   triangle. A sphere over an edge or a vertex shared by several triangles therefore gets exactly one
//   contact and the force is continuous as it crosses from one triangle to the next (no double counting,
//   no jump). This matches the engine's one history row per (sphere, geometry). The limit: a sphere
//   touching two non-coplanar faces of a concave mesh at once (the inside corner of an L-shaped plate)
//   gets only the contact with the nearer face; resolve such corners with two geometries.
// - Sign: a closed, consistently oriented mesh (every edge shared by exactly two triangles, traversed
//   in opposite directions) has an inside. Its gap is signed with the angle-weighted pseudo-normal of
//   the closest feature (Baerentzen & Aanaes 2005, IEEE TVCG 11(3)), which is exact at edges and
//   vertices, so a centre inside the body is pushed out through the nearest surface like the box
//   primitive. A closed mesh wound inwards is flipped at build. Any other mesh (an open sheet, a
//   non-manifold soup) is a two-sided shell: the gap is unsigned and a sphere centre must not cross it.
// - Speed: a bounding-volume hierarchy over the triangles (median split on the longest axis, leaves of
//   up to 4), built once in the local frame; the exact nearest-triangle query is branch and bound, so a
//   plate of 12 to ~1000 triangles costs a few box tests and a handful of triangle tests per sphere.
//   The traversal order is fixed by the tree, so results do not depend on threads.
// - Vertices with equal coordinates are merged at build (an STL repeats every corner per facet), which
//   is what lets edges be matched for the closedness test.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "solver/contact/triangle.hpp"
#include "solver/vec.hpp"

namespace plantdem::dem {

class TriangleMesh {
 public:
  /// Bounding-volume hierarchy node: an inner node has count == 0 and children at this index + 1 and
  /// `second`; a leaf holds triangles [first, first + count) of the reordered arrays.
  struct Node {
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< m, bounding box
    int first = 0, count = 0, second = 0;
  };

  /// #V vertices (m, geometry frame) and #T triangles (indices into the vertices, counter-clockwise
  /// seen from outside for a closed body). Throws InputError: no triangles ("where"), an index out of
  /// range or a degenerate triangle (where_triangle(t), t the input triangle index), a non-finite
  /// coordinate.
  static TriangleMesh build(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                            const std::string& where, const std::function<std::string(int)>& where_triangle);

  const std::vector<Vec3>& vertices() const { return vertices_; }  ///< after merging equal coordinates
  /// Triangles in tree order (wound outwards for a closed mesh).
  const std::vector<std::array<int, 3>>& triangles() const { return tris_; }
  /// Input triangle index of each triangle in tree order.
  const std::vector<int>& input_index() const { return input_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  bool closed() const { return closed_; }
  Vec3 lo() const { return nodes_.front().lo; }  ///< m, bounding box of the mesh
  Vec3 hi() const { return nodes_.front().hi; }
  /// Heap bytes of the mesh and its tree.
  size_t memory_bytes() const;

  struct Gap {
    double distance = 0.0;        ///< m, to the surface; negative inside a closed mesh
    Vec3 normal = Vec3::UnitZ();  ///< unit, from the surface towards the query point
    Vec3 point = Vec3::Zero();    ///< m, closest surface point (geometry frame)
    int triangle = -1;            ///< triangle (tree order) holding the closest point
    TriangleRegion region = TriangleRegion::face;
  };
  /// Gap of the point y (geometry frame) to the mesh, through the tree.
  Gap gap(const Vec3& y) const;
  /// The same over every triangle in order, without the tree (reference for tests).
  Gap gap_brute_force(const Vec3& y) const;

 private:
  // The steps of build(), in order.
  /// Fills vertices_ with the distinct coordinates (first-use order); returns the triangles on them.
  /// Throws InputError for a degenerate triangle.
  std::vector<std::array<int, 3>> merge_vertices(const std::vector<Vec3>& vertices,
                                                 const std::vector<std::array<int, 3>>& triangles,
                                                 const std::function<std::string(int)>& where_triangle);
  /// Sets closed_ and, for a closed mesh, winds the triangles outwards.
  void orient_outwards(std::vector<std::array<int, 3>>& tris);
  /// Closed meshes: the vertices' angle-weighted pseudo-normals (vertex_normal_); returns the edges'.
  std::vector<std::array<Vec3, 3>> pseudo_normals(const std::vector<std::array<int, 3>>& tris,
                                                  const std::vector<Vec3>& normal);
  /// The tree, and the triangles, corners and normals stored in tree order.
  void build_tree(const std::vector<std::array<int, 3>>& tris, const std::vector<Vec3>& normal,
                  const std::vector<std::array<Vec3, 3>>& edge_normal, const std::string& where);
  Gap finish(const Vec3& y, const Vec3& q, int t, TriangleRegion region) const;
  int build_node(int first, int count, std::vector<Vec3>& centroid, int depth);

  std::vector<Vec3> vertices_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<int> input_;
  std::vector<std::array<Vec3, 3>> corners_;      // per triangle, for the query loop
  std::vector<Vec3> face_normal_;                 // unit
  std::vector<std::array<Vec3, 3>> edge_normal_;  // pseudo-normals of edges ab, bc, ca (closed only)
  std::vector<Vec3> vertex_normal_;               // angle-weighted pseudo-normals (closed only)
  std::vector<Node> nodes_;
  bool closed_ = false;
  int depth_ = 0;
};

}  // namespace plantdem::dem
