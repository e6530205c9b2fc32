// Triangle mesh geometries: build (merge, validate, orient, pseudo-normals, tree) and the gap query.
// See mesh_geometry.hpp for the rationale.
#include "solver/mesh_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "solver/error.hpp"

namespace plantdem::dem {

namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxStack = 128;

std::string vec_str(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x(), v.y(), v.z());
  return buf;
}

/// One directed use of an undirected edge by a triangle.
struct EdgeUse {
  int lo, hi;        // vertex indices, lo < hi
  int tri, edge;     // triangle and its edge number (0 = ab, 1 = bc, 2 = ca)
  bool forward;      // traversed lo -> hi
  bool operator<(const EdgeUse& o) const {
    return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : tri != o.tri ? tri < o.tri : edge < o.edge;
  }
};

std::vector<EdgeUse> edge_uses(const std::vector<std::array<int, 3>>& tris) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * tris.size());
  for (int t = 0; t < static_cast<int>(tris.size()); ++t)
    for (int e = 0; e < 3; ++e) {
      const int i = tris[t][e], j = tris[t][(e + 1) % 3];
      uses.push_back({std::min(i, j), std::max(i, j), t, e, i < j});
    }
  std::sort(uses.begin(), uses.end());
  return uses;
}

/// Closed and consistently oriented: every undirected edge used exactly twice, once each way.
bool closed_and_oriented(const std::vector<EdgeUse>& uses) {
  for (size_t k = 0; k < uses.size();) {
    size_t e = k;
    while (e < uses.size() && uses[e].lo == uses[k].lo && uses[e].hi == uses[k].hi) ++e;
    if (e - k != 2 || uses[k].forward == uses[k + 1].forward) return false;
    k = e;
  }
  return true;
}

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

/// Finite coordinates and vertex indices in range.
void check_input(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles,
                 const std::string& where, const std::function<std::string(int)>& where_triangle) {
  if (triangles.empty()) throw InputError(where, "the mesh has no triangles", "give at least one triangle");
  const int nv = static_cast<int>(vertices.size());
  for (int v = 0; v < nv; ++v)
    if (!std::isfinite(vertices[v].squaredNorm()))
      throw InputError(where, "vertex " + std::to_string(v) + " has a non-finite coordinate", "fix the mesh");
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t)
    for (int k : triangles[t])
      if (k < 0 || k >= nv)
        throw InputError(where_triangle(t), "vertex index " + std::to_string(k) + " out of range (there are " +
                         std::to_string(nv) + " vertices, indices 0.." + std::to_string(nv - 1) + ")",
                         "indices are 0-based");
}

}  // namespace

TriangleMesh TriangleMesh::build(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                                 const std::string& where,
                                 const std::function<std::string(int)>& where_triangle) {
  check_input(vertices, triangles, where, where_triangle);
  TriangleMesh m;
  std::vector<std::array<int, 3>> tris = m.merge_vertices(vertices, triangles, where_triangle);
  m.orient_outwards(tris);
  const int nt = static_cast<int>(tris.size());
  std::vector<Vec3> normal(nt);
  for (int t = 0; t < nt; ++t)
    normal[t] = triangle_normal(m.vertices_[tris[t][0]], m.vertices_[tris[t][1]], m.vertices_[tris[t][2]]);
  const std::vector<std::array<Vec3, 3>> edge_normal =
      m.closed_ ? m.pseudo_normals(tris, normal) : std::vector<std::array<Vec3, 3>>{};
  m.build_tree(tris, normal, edge_normal, where);
  return m;
}

std::vector<std::array<int, 3>> TriangleMesh::merge_vertices(
    const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles,
    const std::function<std::string(int)>& where_triangle) {
  // Merge vertices with equal coordinates, in first-use order.
  const int nv = static_cast<int>(vertices.size());
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(nv);
  for (int v = 0; v < nv; ++v) {
    const std::array<double, 3> key{vertices[v].x(), vertices[v].y(), vertices[v].z()};
    auto [it, fresh] = index.emplace(key, static_cast<int>(vertices_.size()));
    if (fresh) vertices_.push_back(vertices[v]);
    remap[v] = it->second;
  }
  std::vector<std::array<int, 3>> tris(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) tris[t][k] = remap[triangles[t][k]];
    const Vec3 &a = vertices_[tris[t][0]], &b = vertices_[tris[t][1]], &c = vertices_[tris[t][2]];
    if (tris[t][0] == tris[t][1] || tris[t][1] == tris[t][2] || tris[t][2] == tris[t][0] ||
        triangle_degenerate(a, b, c))
      throw InputError(where_triangle(static_cast<int>(t)),
                       "degenerate triangle (no area): corners " + vec_str(a) + ", " + vec_str(b) + ", " + vec_str(c),
                       "remove it or re-export the mesh");
  }
  return tris;
}

void TriangleMesh::orient_outwards(std::vector<std::array<int, 3>>& tris) {
  // Closed meshes get a sign; wind them outwards (positive enclosed volume).
  closed_ = closed_and_oriented(edge_uses(tris));
  if (!closed_) return;
  double volume6 = 0.0;
  Vec3 lo = vertices_[0], hi = vertices_[0];
  for (const Vec3& v : vertices_) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vec3 mid = 0.5 * (lo + hi);  // about the middle: less cancellation far from the origin
  for (const auto& t : tris)
    volume6 += (vertices_[t[0]] - mid).dot((vertices_[t[1]] - mid).cross(vertices_[t[2]] - mid));
  const double ext = (hi - lo).norm();
  if (!(std::abs(volume6) > 1e-12 * ext * ext * ext)) {
    closed_ = false;  // encloses nothing (e.g. two coincident sheets): a two-sided shell
  } else if (volume6 < 0.0) {
    for (auto& t : tris) std::swap(t[1], t[2]);
  }
}

std::vector<std::array<Vec3, 3>> TriangleMesh::pseudo_normals(const std::vector<std::array<int, 3>>& tris,
                                                              const std::vector<Vec3>& normal) {
  const int nt = static_cast<int>(tris.size());
  std::vector<std::array<Vec3, 3>> edge_normal(nt, {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  const std::vector<EdgeUse> uses = edge_uses(tris);
  for (size_t k = 0; k < uses.size(); k += 2) {
    const Vec3 n = normal[uses[k].tri] + normal[uses[k + 1].tri];
    edge_normal[uses[k].tri][uses[k].edge] = n;
    edge_normal[uses[k + 1].tri][uses[k + 1].edge] = n;
  }
  vertex_normal_.assign(vertices_.size(), Vec3::Zero());
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = vertices_[tris[t][k]];
      const double angle =
          angle_between(vertices_[tris[t][(k + 1) % 3]] - p, vertices_[tris[t][(k + 2) % 3]] - p);
      vertex_normal_[tris[t][k]] += angle * normal[t];
    }
  return edge_normal;
}

void TriangleMesh::build_tree(const std::vector<std::array<int, 3>>& tris, const std::vector<Vec3>& normal,
                              const std::vector<std::array<Vec3, 3>>& edge_normal, const std::string& where) {
  // Tree over a permutation of the triangles, then everything stored in tree order.
  const int nt = static_cast<int>(tris.size());
  tris_ = tris;
  corners_.resize(nt);
  for (int t = 0; t < nt; ++t)
    corners_[t] = {vertices_[tris[t][0]], vertices_[tris[t][1]], vertices_[tris[t][2]]};
  input_.resize(nt);
  for (int t = 0; t < nt; ++t) input_[t] = t;
  std::vector<Vec3> centroid(nt);
  for (int t = 0; t < nt; ++t) centroid[t] = (corners_[t][0] + corners_[t][1] + corners_[t][2]) / 3.0;
  nodes_.reserve(2 * static_cast<size_t>(nt / kLeafSize + 1));
  build_node(0, nt, centroid, 1);
  if (depth_ + 2 > kMaxStack)  // median splits give depth ~ log2(nt / 4): unreachable in practice
    throw InputError(where, "the mesh is too large for the query stack", "split it into several geometries");
  const std::vector<int> perm = input_;
  std::vector<std::array<int, 3>> tris_sorted(nt);
  std::vector<std::array<Vec3, 3>> corners_sorted(nt);
  face_normal_.resize(nt);
  if (closed_) edge_normal_.resize(nt);
  for (int k = 0; k < nt; ++k) {
    tris_sorted[k] = tris[perm[k]];
    corners_sorted[k] = corners_[perm[k]];
    face_normal_[k] = normal[perm[k]];
    if (closed_) edge_normal_[k] = edge_normal[perm[k]];
  }
  tris_ = std::move(tris_sorted);
  corners_ = std::move(corners_sorted);
}

int TriangleMesh::build_node(int first, int count, std::vector<Vec3>& centroid, int depth) {
  depth_ = std::max(depth_, depth);
  const int idx = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 clo = lo, chi = hi;
  for (int k = first; k < first + count; ++k) {
    const int t = input_[k];
    for (const Vec3& p : corners_[t]) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    clo = clo.cwiseMin(centroid[t]);
    chi = chi.cwiseMax(centroid[t]);
  }
  nodes_[idx].lo = lo;
  nodes_[idx].hi = hi;
  if (count <= kLeafSize) {
    nodes_[idx].first = first;
    nodes_[idx].count = count;
    return idx;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(input_.begin() + first, input_.begin() + first + half, input_.begin() + first + count,
                   [&](int a, int b) { return centroid[a][axis] < centroid[b][axis] || (centroid[a][axis] == centroid[b][axis] && a < b); });
  build_node(first, half, centroid, depth + 1);
  const int second = build_node(first + half, count - half, centroid, depth + 1);
  nodes_[idx].second = second;
  return idx;
}

TriangleMesh::Gap TriangleMesh::finish(const Vec3& y, const Vec3& q, int t, TriangleRegion region) const {
  Gap g;
  g.point = q;
  g.triangle = t;
  g.region = region;
  const Vec3 diff = y - q;
  const double d2 = diff.squaredNorm();
  bool inside = false;
  if (closed_) {
    Vec3 pseudo = face_normal_[t];
    switch (region) {
      case TriangleRegion::face: break;
      case TriangleRegion::edge_ab: pseudo = edge_normal_[t][0]; break;
      case TriangleRegion::edge_bc: pseudo = edge_normal_[t][1]; break;
      case TriangleRegion::edge_ca: pseudo = edge_normal_[t][2]; break;
      case TriangleRegion::vertex_a: pseudo = vertex_normal_[tris_[t][0]]; break;
      case TriangleRegion::vertex_b: pseudo = vertex_normal_[tris_[t][1]]; break;
      case TriangleRegion::vertex_c: pseudo = vertex_normal_[tris_[t][2]]; break;
    }
    inside = diff.dot(pseudo) < 0.0;
  }
  if (d2 > 0.0) {
    const double d = std::sqrt(d2);
    g.distance = inside ? -d : d;
    g.normal = (inside ? -diff : diff) / d;
  } else {
    g.distance = 0.0;
    g.normal = face_normal_[t];
  }
  return g;
}

size_t TriangleMesh::memory_bytes() const {
  return vertices_.capacity() * sizeof(Vec3) + tris_.capacity() * sizeof(tris_[0]) + input_.capacity() * sizeof(int) +
         corners_.capacity() * sizeof(corners_[0]) + face_normal_.capacity() * sizeof(Vec3) +
         edge_normal_.capacity() * sizeof(edge_normal_[0]) + vertex_normal_.capacity() * sizeof(Vec3) +
         nodes_.capacity() * sizeof(Node);
}

TriangleMesh::Gap TriangleMesh::gap(const Vec3& y) const {
  double best = std::numeric_limits<double>::infinity();
  int bt = -1;
  TriangleClosest bc;
  struct Entry {
    int node;
    double d2;
  };
  Entry stack[kMaxStack];
  int sp = 0;
  stack[sp++] = {0, box_distance_squared(y, nodes_[0].lo, nodes_[0].hi)};
  while (sp > 0) {
    const Entry e = stack[--sp];
    if (e.d2 >= best && bt >= 0) continue;
    const Node& n = nodes_[e.node];
    if (n.count > 0) {
      for (int t = n.first; t < n.first + n.count; ++t) {
        const TriangleClosest c = closest_point_on_triangle(y, corners_[t][0], corners_[t][1], corners_[t][2]);
        const double d2 = (y - c.point).squaredNorm();
        if (d2 < best || bt < 0) {
          best = d2;
          bt = t;
          bc = c;
        }
      }
      continue;
    }
    const int l = e.node + 1, r = n.second;
    const double dl = box_distance_squared(y, nodes_[l].lo, nodes_[l].hi);
    const double dr = box_distance_squared(y, nodes_[r].lo, nodes_[r].hi);
    // Push the farther child first so the nearer one is searched first and tightens `best`.
    if (dl <= dr) {
      stack[sp++] = {r, dr};
      stack[sp++] = {l, dl};
    } else {
      stack[sp++] = {l, dl};
      stack[sp++] = {r, dr};
    }
  }
  return finish(y, bc.point, bt, bc.region);
}

TriangleMesh::Gap TriangleMesh::gap_brute_force(const Vec3& y) const {
  double best = std::numeric_limits<double>::infinity();
  int bt = -1;
  TriangleClosest bc;
  for (int t = 0; t < static_cast<int>(corners_.size()); ++t) {
    const TriangleClosest c = closest_point_on_triangle(y, corners_[t][0], corners_[t][1], corners_[t][2]);
    const double d2 = (y - c.point).squaredNorm();
    if (d2 < best || bt < 0) {
      best = d2;
      bt = t;
      bc = c;
    }
  }
  return finish(y, bc.point, bt, bc.region);
}

}  // namespace plantdem::dem
