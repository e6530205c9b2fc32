// Mesh cleaning, point-cloud reconstruction and surface distances (CGAL).
//
// Rationale: scanner output is a triangle soup, not a mesh: duplicated vertices (STL), repeated and
// flipped faces, edges shared by three or more faces, fins, spikes ("nails"), holes and debris. The
// early repairs therefore work on the soup (index arrays), where nothing has to be manifold yet:
//   merge duplicate vertices -> drop degenerate and duplicate faces -> drop the faces on edges with
//   more than two faces (fins and overlaps; the hole they leave is refilled) -> remove spikes (their
//   faces; refilled too) -> PMP::orient_polygon_soup (consistent winding, splits non-manifold vertices).
// The soup is then a valid halfedge mesh (PMP::is_polygon_soup_a_polygon_mesh) and the rest runs on a
// CGAL::Surface_mesh:
//   drop small islands -> collapse geometric degeneracies -> fill holes
//   (PMP::triangulate_refine_and_fair_hole) -> orient outward (PMP::orient_to_bound_a_volume) ->
//   remove self-intersections (PMP::experimental::remove_self_intersections, else cut them out and
//   refill) -> isotropic remesh (PMP::isotropic_remeshing) + tangential relaxation.
// The result is checked (closed, 2-manifold, outward, no self-intersection) or a StageError names the
// step that could not get there. Every step counts what it did in CleanReport::repairs.
//
// Point clouds are wrapped with CGAL::alpha_wrap_3, whose output is watertight, 2-manifold and free
// of self-intersections by construction, at a distance `offset` outside the points; it needs no normals,
// so single-view range scans (one side of a bunny) work as well as full clouds.
//
// All CGAL headers live in this one translation unit: it is the expensive one to compile.
#include "builder/clean.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/tangential_relaxation.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/compute_average_spacing.h>

#include "solver/error.hpp"

namespace plantdem::builder {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<P3>;
using VI = Mesh::Vertex_index;
using FI = Mesh::Face_index;
using HI = Mesh::Halfedge_index;
namespace PMP = CGAL::Polygon_mesh_processing;
using Tri = std::array<std::size_t, 3>;

/// Triangle soup with, per triangle, the index of the raw face it came from (to count reorientations).
struct Soup {
  std::vector<P3> pts;
  std::vector<Tri> tris;
  std::vector<long> origin;
};

struct EdgeHash {
  std::size_t operator()(const std::pair<std::size_t, std::size_t>& e) const {
    return std::hash<std::size_t>()(e.first * 0x9E3779B97F4A7C15ULL ^ e.second);
  }
};
using EdgeKey = std::pair<std::size_t, std::size_t>;
EdgeKey undirected(std::size_t a, std::size_t b) { return a < b ? EdgeKey{a, b} : EdgeKey{b, a}; }

Soup soup_from(const TriMesh& m) {
  Soup s;
  s.pts.reserve(static_cast<std::size_t>(m.V.rows()));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) s.pts.emplace_back(m.V(i, 0), m.V(i, 1), m.V(i, 2));
  s.tris.reserve(static_cast<std::size_t>(m.F.rows()));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    s.tris.push_back({static_cast<std::size_t>(m.F(f, 0)), static_cast<std::size_t>(m.F(f, 1)), static_cast<std::size_t>(m.F(f, 2))});
    s.origin.push_back(static_cast<long>(f));
  }
  return s;
}

/// Keeps the triangles with keep[i] true.
void filter_tris(Soup& s, const std::vector<char>& keep) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    if (!keep[i]) continue;
    s.tris[w] = s.tris[i];
    s.origin[w] = s.origin[i];
    ++w;
  }
  s.tris.resize(w);
  s.origin.resize(w);
}

/// Drops points no triangle uses (left behind by removed faces), renumbering the triangles.
void compact_points(Soup& s) {
  std::vector<std::size_t> map(s.pts.size(), SIZE_MAX);
  std::vector<P3> pts;
  for (auto& t : s.tris)
    for (auto& v : t) {
      if (map[v] == SIZE_MAX) {
        map[v] = pts.size();
        pts.push_back(s.pts[v]);
      }
      v = map[v];
    }
  s.pts.swap(pts);
}

/// Exact duplicates (an STL stores each vertex once per face): sort, then point every copy at the first.
long merge_duplicate_vertices(Soup& s) {
  std::vector<std::size_t> order(s.pts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.pts[a] < s.pts[b]; });
  std::vector<std::size_t> rep(s.pts.size());
  long merged = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && s.pts[order[k]] == s.pts[order[k - 1]]) {
      rep[order[k]] = rep[order[k - 1]];
      ++merged;
    } else {
      rep[order[k]] = order[k];
    }
  }
  for (auto& t : s.tris)
    for (auto& v : t) v = rep[v];
  compact_points(s);
  return merged;
}

/// Faces that repeat a vertex (collapsed by the merge) have no area and no orientation.
long remove_combinatorial_degenerates(Soup& s) {
  std::vector<char> keep(s.tris.size(), 1);
  long n = 0;
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    const Tri& t = s.tris[i];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      keep[i] = 0;
      ++n;
    }
  }
  filter_tris(s, keep);
  return n;
}

/// Same three vertices in either winding: a scanner's overlapping passes. The first copy stays.
long remove_duplicate_faces(Soup& s) {
  struct TriHash {
    std::size_t operator()(const Tri& t) const {
      return (t[0] * 73856093ULL) ^ (t[1] * 19349663ULL) ^ (t[2] * 83492791ULL);
    }
  };
  std::unordered_set<Tri, TriHash> seen;
  seen.reserve(s.tris.size() * 2);
  std::vector<char> keep(s.tris.size(), 1);
  long n = 0;
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    Tri k = s.tris[i];
    std::sort(k.begin(), k.end());
    if (!seen.insert(k).second) {
      keep[i] = 0;
      ++n;
    }
  }
  filter_tris(s, keep);
  return n;
}

/// An edge with three or more faces (a fin, a folded flap, two overlapping sheets). Per such edge the
/// two faces that best continue a surface are kept and the rest dropped: a face scores by how many of
/// its other edges are ordinary (exactly two faces), so a fin (free edges) loses against the sheet it
/// stands on; among the best-scoring partners, the one running the edge the other way (consistent winding) wins.
/// Repeated until no edge has more than two faces. Returns the number of faces removed.
long remove_non_manifold_edge_faces(Soup& s) {
  long removed = 0;
  for (int pass = 0; pass < 4; ++pass) {
    std::unordered_map<EdgeKey, std::vector<std::size_t>, EdgeHash> on_edge;
    on_edge.reserve(s.tris.size() * 3);
    for (std::size_t i = 0; i < s.tris.size(); ++i)
      for (int k = 0; k < 3; ++k) on_edge[undirected(s.tris[i][k], s.tris[i][(k + 1) % 3])].push_back(i);
    std::vector<char> keep(s.tris.size(), 1);
    long dropped = 0;
    auto score = [&](std::size_t f, const EdgeKey& e) {
      int n = 0;
      const Tri& t = s.tris[f];
      for (int k = 0; k < 3; ++k) {
        const EdgeKey o = undirected(t[k], t[(k + 1) % 3]);
        if (o != e && on_edge[o].size() == 2) ++n;
      }
      return n;
    };
    auto runs_forward = [&](std::size_t f, const EdgeKey& e) {  // does face f traverse e.first -> e.second?
      const Tri& t = s.tris[f];
      for (int k = 0; k < 3; ++k)
        if (t[k] == e.first && t[(k + 1) % 3] == e.second) return true;
      return false;
    };
    for (auto& entry : on_edge) {
      const auto& e = entry.first;  // a named reference, not a binding: lambdas capture it in C++17 too
      const auto& faces = entry.second;
      std::vector<std::size_t> live;
      for (std::size_t f : faces)
        if (keep[f]) live.push_back(f);
      if (live.size() <= 2) continue;
      std::stable_sort(live.begin(), live.end(), [&](std::size_t a, std::size_t b) { return score(a, e) > score(b, e); });
      const std::size_t first = live[0];
      std::size_t partner = live[1];
      // Shape first (a flipped face of the sheet beats a fin), winding among equals.
      const int best = score(live[1], e);
      for (std::size_t i = 1; i < live.size() && score(live[i], e) == best; ++i) {
        if (runs_forward(live[i], e) != runs_forward(first, e)) {
          partner = live[i];
          break;
        }
      }
      for (std::size_t f : live)
        if (f != first && f != partner) {
          keep[f] = 0;
          ++dropped;
        }
    }
    if (dropped == 0) break;
    filter_tris(s, keep);
    removed += dropped;
  }
  return removed;
}

/// The paper's "deleting the nail": a vertex whose distance from the centroid of its neighbours exceeds
/// `factor` times the mean length of its link (the edges opposite it in its faces, which a spike does
/// not lengthen, unlike its own edges). Its faces are removed and the hole refilled later. Repeated a
/// few times so a spike of several vertices is removed tip first.
long remove_spikes(Soup& s, double factor) {
  long removed = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const std::size_t n = s.pts.size();
    std::vector<std::vector<std::size_t>> nbr(n);
    std::vector<double> link_sum(n, 0.0);
    std::vector<int> link_n(n, 0);
    for (const Tri& t : s.tris) {
      for (int k = 0; k < 3; ++k) {
        const std::size_t v = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
        nbr[v].push_back(a);
        nbr[v].push_back(b);
        link_sum[v] += std::sqrt(CGAL::squared_distance(s.pts[a], s.pts[b]));
        ++link_n[v];
      }
    }
    std::vector<char> spike(n, 0);
    long found = 0;
    for (std::size_t v = 0; v < n; ++v) {
      auto& nb = nbr[v];
      if (nb.size() < 6) continue;  // fewer than 3 faces: not enough ring to judge
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      double cx = 0, cy = 0, cz = 0;
      for (std::size_t u : nb) {
        cx += s.pts[u].x();
        cy += s.pts[u].y();
        cz += s.pts[u].z();
      }
      const double inv = 1.0 / static_cast<double>(nb.size());
      const P3 c(cx * inv, cy * inv, cz * inv);
      const double link = link_sum[v] / link_n[v];
      if (link > 0 && std::sqrt(CGAL::squared_distance(s.pts[v], c)) > factor * link) {
        spike[v] = 1;
        ++found;
      }
    }
    if (found == 0) break;
    removed += found;
    std::vector<char> keep(s.tris.size(), 1);
    for (std::size_t i = 0; i < s.tris.size(); ++i)
      for (std::size_t v : s.tris[i])
        if (spike[v]) keep[i] = 0;
    filter_tris(s, keep);
    compact_points(s);
  }
  return removed;
}

/// PMP::orient_polygon_soup: consistent winding per component; vertices where the faces do not form
/// one fan are duplicated so that the soup becomes a combinatorial manifold. Returns the number of
/// vertices split.
long orient_and_split(Soup& s) {
  const std::size_t before = s.pts.size();
  PMP::orient_polygon_soup(s.pts, s.tris);
  return static_cast<long>(s.pts.size() - before);
}

/// Soup -> Surface_mesh, face i from triangle i, with the raw-face origin kept as a face property.
Mesh build_mesh(const Soup& s, const std::string& stage) {
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.tris)) {
    throw StageError(stage, "the repaired triangles still do not form a manifold surface");
  }
  Mesh m;
  m.reserve(static_cast<Mesh::size_type>(s.pts.size()), static_cast<Mesh::size_type>(3 * s.tris.size()),
            static_cast<Mesh::size_type>(s.tris.size()));
  std::vector<VI> vmap(s.pts.size());
  for (std::size_t i = 0; i < s.pts.size(); ++i) vmap[i] = m.add_vertex(s.pts[i]);
  auto origin = m.add_property_map<FI, long>("f:origin", -1L).first;
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    const FI f = m.add_face(vmap[s.tris[i][0]], vmap[s.tris[i][1]], vmap[s.tris[i][2]]);
    if (f == Mesh::null_face()) throw StageError(stage, "triangle " + std::to_string(i) + " cannot join the surface");
    origin[f] = s.origin[i];
  }
  for (VI v : m.vertices())
    if (m.is_isolated(v)) m.remove_vertex(v);
  m.collect_garbage();
  return m;
}

Soup soup_from_mesh(const Mesh& m, const std::vector<char>* drop = nullptr) {
  Soup s;
  std::vector<std::size_t> idx(m.number_of_vertices() + m.number_of_removed_vertices(), SIZE_MAX);
  for (VI v : m.vertices()) {
    idx[v] = s.pts.size();
    s.pts.push_back(m.point(v));
  }
  const auto [origin, has_origin] = m.property_map<FI, long>("f:origin");
  for (FI f : m.faces()) {
    if (drop != nullptr && (*drop)[f]) continue;
    Tri t{};
    int k = 0;
    for (VI v : CGAL::vertices_around_face(m.halfedge(f), m)) t[static_cast<std::size_t>(k++)] = idx[v];
    s.tris.push_back(t);
    s.origin.push_back(has_origin ? origin[f] : -1L);
  }
  compact_points(s);
  return s;
}

/// Components (by faces) smaller than `fraction` of the largest are removed. Returns components removed.
long remove_islands(Mesh& m, double fraction, long* faces_removed = nullptr) {
  auto fcc = m.add_property_map<FI, std::size_t>("f:cc", 0).first;
  const std::size_t ncc = PMP::connected_components(m, fcc);
  std::vector<std::size_t> size(ncc, 0);
  for (FI f : m.faces()) ++size[fcc[f]];
  const std::size_t largest = ncc ? *std::max_element(size.begin(), size.end()) : 0;
  std::vector<std::size_t> drop;
  long nf = 0;
  for (std::size_t c = 0; c < ncc; ++c) {
    if (static_cast<double>(size[c]) < fraction * static_cast<double>(largest)) {
      drop.push_back(c);
      nf += static_cast<long>(size[c]);
    }
  }
  if (!drop.empty()) PMP::remove_connected_components(m, drop, fcc);
  m.remove_property_map(fcc);
  m.collect_garbage();
  if (faces_removed != nullptr) *faces_removed += nf;
  return static_cast<long>(drop.size());
}

/// Fills every boundary loop: triangulate (minimum-weight, PMP::triangulate_hole), refine to the local
/// edge density and fair (bi-Laplacian, tangent-continuous with the rim) so the patch follows the
/// surrounding curvature. Returns holes filled; throws when a border remains.
long fill_holes(Mesh& m) {
  std::vector<HI> borders;
  PMP::extract_boundary_cycles(m, std::back_inserter(borders));
  const auto [origin, has_origin] = m.property_map<FI, long>("f:origin");
  long filled = 0;
  for (HI h : borders) {
    if (!m.is_border(h)) continue;  // an earlier fill may have closed this loop
    std::vector<FI> new_faces;
    std::vector<VI> new_vertices;
    PMP::triangulate_refine_and_fair_hole(m, h, std::back_inserter(new_faces), std::back_inserter(new_vertices));
    if (has_origin)
      for (FI f : new_faces) origin[f] = -1;
    if (!new_faces.empty()) ++filled;
  }
  long remaining = 0;
  borders.clear();
  PMP::extract_boundary_cycles(m, std::back_inserter(borders));
  remaining = static_cast<long>(borders.size());
  if (remaining > 0) throw StageError("fill holes", std::to_string(remaining) + " holes remain unfilled");
  return filled;
}

using FacePairs = std::vector<std::pair<FI, FI>>;
FacePairs self_intersection_pairs(const Mesh& m) {
  FacePairs pairs;
  PMP::self_intersections(m.faces(), m, std::back_inserter(pairs));
  return pairs;
}

/// Fallback for what PMP::experimental::remove_self_intersections leaves: cut out the intersecting
/// faces and a ring of neighbours, re-split the soup into a manifold and refill the holes.
void cut_and_refill(Mesh& m, const FacePairs& pairs, double island_fraction) {
  std::vector<char> drop(m.number_of_faces() + m.number_of_removed_faces(), 0);
  std::vector<VI> touched;
  for (const auto& [a, b] : pairs)
    for (FI f : {a, b})
      for (VI v : CGAL::vertices_around_face(m.halfedge(f), m)) touched.push_back(v);
  for (VI v : touched)
    for (FI f : CGAL::faces_around_target(m.halfedge(v), m))
      if (f != Mesh::null_face()) drop[f] = 1;
  Soup s = soup_from_mesh(m, &drop);
  orient_and_split(s);
  m = build_mesh(s, "remove self-intersections");
  remove_islands(m, island_fraction);
  fill_holes(m);
}

/// Removes self-intersections; returns the number of intersecting face pairs found at the start.
long remove_self_intersections(Mesh& m, double island_fraction, bool try_cgal_first) {
  FacePairs pairs = self_intersection_pairs(m);
  const long found = static_cast<long>(pairs.size());
  if (pairs.empty()) return 0;
  if (try_cgal_first) {
    PMP::experimental::remove_self_intersections(m.faces(), m, CGAL::parameters::preserve_genus(false));
    m.collect_garbage();
    if (!CGAL::is_closed(m)) fill_holes(m);
    pairs = self_intersection_pairs(m);
  }
  for (int round = 0; round < 4 && !pairs.empty(); ++round) {
    cut_and_refill(m, pairs, island_fraction);
    pairs = self_intersection_pairs(m);
  }
  if (!pairs.empty()) {
    throw StageError("remove self-intersections", std::to_string(pairs.size()) + " intersecting face pairs remain");
  }
  return found;
}

Eigen::Vector3d normal_of(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

/// Faces whose final winding is opposite to the raw file's (flipped faces put right).
long count_reoriented(const Mesh& m, const TriMesh& raw) {
  const auto [origin, has_origin] = m.property_map<FI, long>("f:origin");
  if (!has_origin) return 0;
  long n = 0;
  for (FI f : m.faces()) {
    const long o = origin[f];
    if (o < 0) continue;
    std::array<Eigen::Vector3d, 3> p;
    int k = 0;
    for (VI v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      const P3& q = m.point(v);
      p[static_cast<std::size_t>(k++)] = Eigen::Vector3d(q.x(), q.y(), q.z());
    }
    const auto r = raw.F.row(o);
    const Eigen::Vector3d nr = normal_of(raw.V.row(r(0)).transpose(), raw.V.row(r(1)).transpose(), raw.V.row(r(2)).transpose());
    if (nr.dot(normal_of(p[0], p[1], p[2])) < 0) ++n;
  }
  return n;
}

TriMesh to_trimesh(Mesh& m) {
  m.collect_garbage();
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(m.number_of_vertices()), 3);
  for (VI v : m.vertices()) {
    const P3& p = m.point(v);
    out.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  out.F.resize(static_cast<Eigen::Index>(m.number_of_faces()), 3);
  for (FI f : m.faces()) {
    int k = 0;
    for (VI v : CGAL::vertices_around_face(m.halfedge(f), m)) out.F(static_cast<Eigen::Index>(f.idx()), k++) = static_cast<int>(v.idx());
  }
  return out;
}

/// What PMP::orient_to_bound_a_volume needs, checked before each call: a closed surface, not empty,
/// each of whose shells encloses some volume. CGAL leaves anything else undefined (it crashed on a
/// shell of two faces back to back, which is what hole filling makes of a lone triangle, and on the
/// empty mesh the self-intersection repair leaves of a surface that crosses itself everywhere), so
/// such a surface is refused here, naming the step `after` which it was found. Fewer than 4 faces (a
/// tetrahedron's) or a volume below 1e-9 of the cube of its bounding-box diagonal is no volume.
void check_bounds_a_volume(Mesh& m, const std::string& after) {
  const std::string fix = "the scan holds fragments rather than an organ's surface: re-export or re-scan it";
  if (m.number_of_faces() == 0) throw StageError("orient", "no face is left " + after + "; " + fix);
  if (!CGAL::is_closed(m))
    throw StageError("orient", "the surface " + after + " is not closed, so it bounds no volume; " + fix);
  auto fcc = m.add_property_map<FI, std::size_t>("f:shell", 0).first;
  const std::size_t shells = PMP::connected_components(m, fcc);
  std::vector<long> faces(shells, 0);
  std::vector<double> volume(shells, 0.0);
  std::vector<CGAL::Bbox_3> box(shells);
  std::vector<P3> origin(shells);
  for (FI f : m.faces()) {
    const std::size_t c = fcc[f];
    std::array<P3, 3> p;
    int k = 0;
    for (VI v : CGAL::vertices_around_face(m.halfedge(f), m)) p[static_cast<std::size_t>(k++)] = m.point(v);
    if (faces[c]++ == 0) origin[c] = p[0];
    box[c] += p[0].bbox() + p[1].bbox() + p[2].bbox();
    volume[c] +=
        CGAL::scalar_product(p[0] - origin[c], CGAL::cross_product(p[1] - origin[c], p[2] - origin[c])) / 6.0;
  }
  m.remove_property_map(fcc);
  for (std::size_t c = 0; c < shells; ++c) {
    const double diag =
        std::sqrt(CGAL::square(box[c].xmax() - box[c].xmin()) + CGAL::square(box[c].ymax() - box[c].ymin()) +
                  CGAL::square(box[c].zmax() - box[c].zmin()));
    if (faces[c] < 4 || !(std::abs(volume[c]) > 1e-9 * diag * diag * diag))
      throw StageError("orient", "a closed piece of " + std::to_string(faces[c]) + " faces (of " +
                                     std::to_string(m.number_of_faces()) + ") " + after +
                                     " bounds no volume; " + fix);
  }
}

double largest_extent(const std::vector<P3>& pts) {
  if (pts.empty()) return 0.0;
  const CGAL::Bbox_3 b = CGAL::bbox_3(pts.begin(), pts.end());
  return std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
}

/// The guarantees of the header, checked on the final mesh; fills the report or throws naming the check.
void final_checks(Mesh& m, CleanReport& report, const std::string& stage) {
  report.closed = CGAL::is_closed(m);
  const TriMesh t = to_trimesh(m);
  report.manifold = is_manifold(t);
  report.self_intersections = static_cast<long>(self_intersection_pairs(m).size());
  report.outward = report.closed && report.self_intersections == 0 && PMP::is_outward_oriented(m) && PMP::volume(m) > 0;
  if (!report.closed) throw StageError(stage, "the mesh is not closed");
  if (!report.manifold) throw StageError(stage, "the mesh is not 2-manifold");
  if (report.self_intersections > 0) {
    throw StageError(stage, std::to_string(report.self_intersections) + " self-intersecting face pairs remain");
  }
  if (!report.outward) throw StageError(stage, "the faces do not point outward");
}

}  // namespace

TriMesh clean_mesh(const TriMesh& raw, const CleanOptions& opt, CleanReport& report) {
  if (raw.F.rows() == 0) throw StageError("clean", "the input has no faces (a point cloud: reconstruct it first)");
  if (raw.F.minCoeff() < 0 || raw.F.maxCoeff() >= raw.V.rows()) throw StageError("clean", "a face refers to a missing vertex");
  if (raw.F.rows() < 4)
    throw StageError("clean",
                     "the surface has " + std::to_string(raw.F.rows()) +
                         " faces, fewer than the 4 of the smallest closed surface; give the whole scan");
  auto& r = report.repairs;
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* step) {
    const auto t1 = std::chrono::steady_clock::now();
    report.seconds[step] += std::chrono::duration<double>(t1 - t0).count();
    t0 = t1;
  };

  Soup s = soup_from(raw);
  r["duplicate_vertices_merged"] = merge_duplicate_vertices(s);
  r["degenerate_faces_removed"] = remove_combinatorial_degenerates(s);
  r["duplicate_faces_removed"] = remove_duplicate_faces(s);
  lap("merge_and_degenerates");
  const long nm_faces = remove_non_manifold_edge_faces(s);
  compact_points(s);
  lap("non_manifold");
  r["spikes_removed"] = remove_spikes(s, opt.spike_factor);
  lap("spikes");
  const long nm_split = orient_and_split(s);
  r["non_manifold_edge_faces_removed"] = nm_faces;
  r["non_manifold_vertices_split"] = nm_split;
  r["non_manifold_repaired"] = nm_faces + nm_split;
  if (s.tris.empty()) throw StageError("non-manifold repair", "no face is left after removing non-manifold parts");

  Mesh m = build_mesh(s, "non-manifold repair");
  lap("non_manifold");
  long island_faces = 0;
  r["islands_removed"] = remove_islands(m, opt.island_fraction, &island_faces);
  r["island_faces_removed"] = island_faces;
  lap("islands");

  // Zero-area triangles (three collinear points) are collapsed or flipped away; deleting them would
  // leave zero-width holes that no triangulation can fill with non-degenerate faces.
  {
    std::vector<FI> degenerate;
    PMP::degenerate_faces(m, std::back_inserter(degenerate));
    if (!degenerate.empty()) {
      PMP::remove_degenerate_faces(m);
      m.collect_garbage();
    }
    r["degenerate_faces_removed"] += static_cast<long>(degenerate.size());
  }
  lap("merge_and_degenerates");

  r["holes_filled"] = fill_holes(m);
  lap("fill_holes");

  check_bounds_a_volume(m, "after hole filling");
  PMP::orient_to_bound_a_volume(m);
  r["faces_reoriented"] = count_reoriented(m, raw);
  lap("orient");

  r["self_intersections_removed"] = remove_self_intersections(m, opt.island_fraction, true);
  check_bounds_a_volume(m, "after removing self-intersections");
  PMP::orient_to_bound_a_volume(m);  // patches refilled by the repair follow their rim; recheck
  lap("self_intersections");

  // Isotropic remesh (Botsch & Kobbelt 2004 split/collapse/flip, vertices projected back onto the
  // input surface), then tangential relaxation to even out the triangles without moving the surface.
  // Three iterations settle the edge lengths; more only cost time on 200k-face scans. The remesher's
  // own relaxation step is off: in CGAL 5.5 it reads past its edge-status map at a vertex whose faces
  // are all degenerate (CGAL issue 7345; a damaged scan in fuzz/corpus/scan/ met it, a segfault). The
  // relaxation is run here instead, one step per remeshing iteration, where no such map is read.
  const double extent = largest_extent(std::vector<P3>(m.points().begin(), m.points().end()));
  const double target = opt.target_edge > 0 ? opt.target_edge : extent / 60.0;
  const unsigned iterations = 3;
  PMP::isotropic_remeshing(m.faces(), target, m,
                           CGAL::parameters::number_of_iterations(iterations).number_of_relaxation_steps(0));
  m.collect_garbage();
  r["remesh_iterations"] = static_cast<long>(iterations);
  lap("remesh");
  const unsigned relax = iterations + static_cast<unsigned>(std::max(0, opt.smooth_iterations));
  PMP::tangential_relaxation(m, CGAL::parameters::number_of_iterations(relax));
  r["smooth_iterations"] = opt.smooth_iterations;
  lap("smooth");

  // Remeshing a thin part can let two sheets touch; repair locally (the CGAL pass would re-smooth).
  r["self_intersections_removed"] += remove_self_intersections(m, opt.island_fraction, false);
  check_bounds_a_volume(m, "after remeshing");
  if (!PMP::is_outward_oriented(m)) PMP::orient_to_bound_a_volume(m);
  lap("self_intersections");

  final_checks(m, report, "clean");
  lap("final_checks");
  return to_trimesh(m);
}

TriMesh reconstruct_surface(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals, CleanReport& report,
                            double island_fraction) {
  (void)normals;  // the alpha wrap needs no normals (see the header)
  const auto t0 = std::chrono::steady_clock::now();
  if (points.rows() < 4) throw StageError("reconstruct", "fewer than 4 points");
  std::vector<P3> pts;
  pts.reserve(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) pts.emplace_back(points(i, 0), points(i, 1), points(i, 2));

  // alpha: the largest gap the wrap bridges. It must exceed the sampling spacing (else the wrap
  // threads between points); 4 mean spacings bridges scanner sampling, diagonal/300 bounds the output
  // size for very dense clouds. offset: how far outside the points the surface lies (alpha/30 after
  // CGAL's examples, e.g. 0.07 mm for 0.5 mm sampling).
  const double spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(pts, 6);
  const CGAL::Bbox_3 b = CGAL::bbox_3(pts.begin(), pts.end());
  const double diag = std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                                CGAL::square(b.zmax() - b.zmin()));
  const double alpha = std::max(4.0 * spacing, diag / 300.0);
  const double offset = alpha / 30.0;
  Mesh m;
  CGAL::alpha_wrap_3(pts, alpha, offset, m);
  if (m.is_empty()) throw StageError("reconstruct", "the alpha wrap produced no surface");
  auto& r = report.repairs;
  r["reconstructed_points"] = static_cast<long>(pts.size());
  r["reconstruct_alpha_um"] = std::lround(alpha * 1e6);
  r["reconstruct_offset_um"] = std::lround(offset * 1e6);
  long island_faces = 0;
  r["islands_removed"] = remove_islands(m, island_fraction, &island_faces);  // shells around stray points
  r["island_faces_removed"] = island_faces;
  r["reconstructed_faces"] = static_cast<long>(m.number_of_faces());
  final_checks(m, report, "reconstruct");
  report.seconds["reconstruct"] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return to_trimesh(m);
}

namespace {
using TriVec = std::vector<K::Triangle_3>;
using Prim = CGAL::AABB_triangle_primitive<K, TriVec::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Prim>>;

TriVec triangles(const TriMesh& m) {
  TriVec t;
  t.reserve(static_cast<std::size_t>(m.F.rows()));
  auto p = [&](int i) { return P3(m.V(i, 0), m.V(i, 1), m.V(i, 2)); };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    K::Triangle_3 tri(p(m.F(f, 0)), p(m.F(f, 1)), p(m.F(f, 2)));
    if (!tri.is_degenerate()) t.push_back(tri);
  }
  return t;
}

/// Largest distance from samples of `from` (its vertices, plus face centroids and edge midpoints of a
/// surface) to the surface `to`.
double one_sided(const TriMesh& from, const TriMesh& to) {
  const TriVec tris = triangles(to);
  if (tris.empty()) throw StageError("hausdorff", "the target surface has no non-degenerate face");
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  double worst = 0;
  auto probe = [&](const Eigen::Vector3d& q) {
    worst = std::max(worst, tree.squared_distance(P3(q.x(), q.y(), q.z())));
  };
  for (Eigen::Index i = 0; i < from.V.rows(); ++i) probe(from.V.row(i).transpose());
  for (Eigen::Index f = 0; f < from.F.rows(); ++f) {
    const Eigen::Vector3d a = from.V.row(from.F(f, 0)).transpose(), b = from.V.row(from.F(f, 1)).transpose(),
                          c = from.V.row(from.F(f, 2)).transpose();
    probe((a + b + c) / 3.0);
    probe((a + b) / 2.0);
    probe((b + c) / 2.0);
    probe((c + a) / 2.0);
  }
  return std::sqrt(worst);
}
}  // namespace

Eigen::VectorXd point_distances(const Eigen::MatrixX3d& points, const TriMesh& surface) {
  const TriVec tris = triangles(surface);
  if (tris.empty()) throw StageError("distance", "the surface has no non-degenerate face");
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  Eigen::VectorXd d(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    d(i) = std::sqrt(tree.squared_distance(P3(points(i, 0), points(i, 1), points(i, 2))));
  return d;
}

double hausdorff_distance(const TriMesh& a, const TriMesh& b) {
  if (a.is_point_cloud() && b.is_point_cloud()) throw StageError("hausdorff", "two point clouds have no surface to measure to");
  if (a.is_point_cloud()) return one_sided(a, b);
  if (b.is_point_cloud()) return one_sided(b, a);
  return std::max(one_sided(a, b), one_sided(b, a));
}

bool is_closed(const TriMesh& m) {
  if (m.F.rows() == 0) return false;
  std::unordered_map<EdgeKey, int, EdgeHash> count;
  count.reserve(static_cast<std::size_t>(m.F.rows()) * 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++count[undirected(static_cast<std::size_t>(m.F(f, k)), static_cast<std::size_t>(m.F(f, (k + 1) % 3)))];
  return std::all_of(count.begin(), count.end(), [](const auto& e) { return e.second >= 2; });
}

bool is_manifold(const TriMesh& m) {
  if (m.F.rows() == 0) return false;
  std::unordered_map<EdgeKey, int, EdgeHash> count;
  count.reserve(static_cast<std::size_t>(m.F.rows()) * 3);
  const auto nv = static_cast<std::size_t>(m.V.rows());
  std::vector<std::vector<std::size_t>> vf(nv);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const std::size_t a = static_cast<std::size_t>(m.F(f, 0)), b = static_cast<std::size_t>(m.F(f, 1)),
                      c = static_cast<std::size_t>(m.F(f, 2));
    if (a == b || b == c || a == c || std::max({a, b, c}) >= nv) return false;
    for (std::size_t v : {a, b, c}) vf[v].push_back(static_cast<std::size_t>(f));
    ++count[undirected(a, b)];
    ++count[undirected(b, c)];
    ++count[undirected(c, a)];
  }
  for (const auto& e : count)
    if (e.second > 2) return false;
  // Vertex manifoldness: the faces around each vertex must form one fan, i.e. one connected set
  // when faces sharing an edge through the vertex are joined.
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& fs = vf[v];
    if (fs.size() < 2) continue;
    std::vector<std::size_t> parent(fs.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    auto find = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::unordered_map<std::size_t, std::size_t> by_other;  // other vertex of an edge at v -> fan slot
    for (std::size_t i = 0; i < fs.size(); ++i) {
      const auto f = static_cast<Eigen::Index>(fs[i]);
      for (int k = 0; k < 3; ++k) {
        const auto u = static_cast<std::size_t>(m.F(f, k));
        if (u == v) continue;
        auto [it, fresh] = by_other.emplace(u, i);
        if (!fresh) parent[find(i)] = find(it->second);
      }
    }
    const std::size_t root = find(0);
    for (std::size_t i = 1; i < fs.size(); ++i)
      if (find(i) != root) return false;
  }
  return true;
}

long count_self_intersections(const TriMesh& m) {
  if (m.F.rows() == 0) return 0;
  Soup s = soup_from(m);
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.tris)) {
    // Non-manifold input: split it into a manifold soup first; faces that met only at a split
    // vertex or edge then count as touching, which is a defect of the input too.
    merge_duplicate_vertices(s);
    remove_combinatorial_degenerates(s);
    orient_and_split(s);
  }
  Mesh mesh = build_mesh(s, "self-intersection check");
  return static_cast<long>(self_intersection_pairs(mesh).size());
}

}  // namespace plantdem::builder
