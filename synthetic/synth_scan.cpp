// Synthetic corm scans (SYNTHETIC DATA, no real taro was scanned).
//
// Why the shape is built the way it is:
// - Base grid: a cube-sphere (each cube face an n x n grid, equal-angle mapped) rather than a
//   latitude-longitude sphere, so there are no poles with 2n-valent vertices; valences are 3-6, as in
//   the output of a scanner's meshing step.
// - Shape: a radial function r(direction) with low-order harmonic bumps (a two-fold "shoulder" mode,
//   four lobes round the equator, an egg-like P3 term), a squarer top (superellipse exponent > 2 in the
//   upper half) and a taper of the horizontal section towards the top. Every term is even in x and in
//   y, so the clean surface is mirror-symmetric about the xz and yz planes: its principal axes of
//   inertia are the generator's axes, and the truth dimensions (axis-aligned extents) are also its
//   principal-frame extents, which is what mesh-to-model reports. The shoulder mode is zero at the
//   equator (it does not move the x extent) but elongates the upper and lower shoulders along x, so the
//   two horizontal second moments differ by a few per cent even when length ~ width (the mother corm,
//   64.46 vs 64.26 mm): the horizontal principal directions of a cleaned scan are then well determined.
// - Truth: measured on the clean closed polyhedron (divergence theorem volume, axis-aligned extents)
//   after it is scaled to exactly the requested dims, before any artefact is added.
// - Artefacts, in this order so that each stays countable: noise along vertex normals, spikes (one
//   vertex pulled far out: the paper's "nail"), holes (patches of faces removed), fins on existing
//   edges (non-manifold), duplicate faces, flipped faces, then islands (scanner table, debris) and a
//   shuffle of the face order.
// Determinism: std::mt19937_64's output sequence is fixed by the standard; the uniform and normal
// variates are derived from it here (53-bit uniforms, Box-Muller), not by the standard library's
// distributions, whose algorithms differ between implementations. Each artefact draws from its own
// stream (seed mixed with a stage number), so changing one count does not move the others.
#include "synthetic/synth_scan.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::synthetic {

namespace {

using Eigen::Index;
using Eigen::Vector3d;
using Face = std::array<int, 3>;

// ---------------------------------------------------------------------------------------------
// Deterministic random numbers.

// SplitMix64 (Steele, Lea, Flood 2014): turns (seed, stage) into well-separated stream seeds.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stage) : gen_(splitmix64(seed ^ splitmix64(stage))) {}

  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer in [0, n), by rejection so that no value is favoured.
  int index(int n) {
    const auto range = static_cast<std::uint64_t>(n);
    const std::uint64_t limit =
        std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % range;
    std::uint64_t x = 0;
    do {
      x = gen_();
    } while (x >= limit);
    return static_cast<int>(x % range);
  }

  /// Standard normal by Box-Muller; the second variate of each pair is kept for the next call.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 gen_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Stage numbers of the random streams (fixed: changing them changes every generated scan).
enum Stream : std::uint64_t {
  kNoise = 1,
  kSpikes = 2,
  kHoles = 3,
  kFins = 4,
  kDuplicates = 5,
  kFlips = 6,
  kIslands = 7,
  kShuffle = 8
};

// ---------------------------------------------------------------------------------------------
// The clean surface.

struct Soup {
  std::vector<Vector3d> V;
  std::vector<Face> F;
};

builder::TriMesh to_mesh(const Soup& s) {
  builder::TriMesh m;
  m.V.resize(static_cast<Index>(s.V.size()), 3);
  m.F.resize(static_cast<Index>(s.F.size()), 3);
  for (std::size_t i = 0; i < s.V.size(); ++i) m.V.row(static_cast<Index>(i)) = s.V[i].transpose();
  for (std::size_t i = 0; i < s.F.size(); ++i)
    for (int k = 0; k < 3; ++k) m.F(static_cast<Index>(i), k) = s.F[i][static_cast<std::size_t>(k)];
  return m;
}

/// Unit sphere as a cube-sphere: each cube face an n x n grid, equal-angle mapped (tan), faces
/// counter-clockwise seen from outside. Lattice points on cube edges are shared, so the mesh is closed.
Soup unit_cube_sphere(int n) {
  Soup s;
  std::unordered_map<std::int64_t, int> index;
  const std::int64_t m = n + 1;
  auto vertex = [&](const std::array<int, 3>& ijk) {
    const std::int64_t key = (ijk[0] * m + ijk[1]) * m + ijk[2];
    if (auto it = index.find(key); it != index.end()) return it->second;
    Vector3d p;
    for (int a = 0; a < 3; ++a) {
      const double t = 2.0 * ijk[static_cast<std::size_t>(a)] / n - 1.0;
      p[a] = std::tan(t * std::numbers::pi / 4.0);
    }
    const int id = static_cast<int>(s.V.size());
    s.V.push_back(p.normalized());
    index.emplace(key, id);
    return id;
  };
  auto add_tri = [&](int a, int b, int c) {
    const Vector3d nrm = (s.V[static_cast<std::size_t>(b)] - s.V[static_cast<std::size_t>(a)])
                             .cross(s.V[static_cast<std::size_t>(c)] - s.V[static_cast<std::size_t>(a)]);
    const Vector3d mid = s.V[static_cast<std::size_t>(a)] + s.V[static_cast<std::size_t>(b)] +
                         s.V[static_cast<std::size_t>(c)];
    if (nrm.dot(mid) >= 0.0) {
      s.F.push_back({a, b, c});
    } else {
      s.F.push_back({a, c, b});
    }
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side : {0, n}) {
      const int b = (axis + 1) % 3;
      const int c = (axis + 2) % 3;
      for (int p = 0; p < n; ++p) {
        for (int q = 0; q < n; ++q) {
          auto at = [&](int dp, int dq) {
            std::array<int, 3> ijk{};
            ijk[static_cast<std::size_t>(axis)] = side;
            ijk[static_cast<std::size_t>(b)] = p + dp;
            ijk[static_cast<std::size_t>(c)] = q + dq;
            return vertex(ijk);
          };
          const int v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
          auto pos = [&](int v) { return s.V[static_cast<std::size_t>(v)]; };
          // The shorter diagonal gives the better-shaped pair of triangles on the skewed corner cells.
          if ((pos(v00) - pos(v11)).squaredNorm() <= (pos(v10) - pos(v01)).squaredNorm()) {
            add_tri(v00, v10, v11);
            add_tri(v00, v11, v01);
          } else {
            add_tri(v00, v10, v01);
            add_tri(v10, v11, v01);
          }
        }
      }
    }
  }
  return s;
}

/// The corm shape on a unit direction d (before scaling to dims). Every term is even in x and in y
/// (see the rationale at the top), polynomial in the components of d so it is smooth at the poles.
Vector3d corm_point(const Vector3d& d, const SynthScanOptions& opt) {
  const double x = d.x(), y = d.y(), c = d.z();
  const double s2 = x * x + y * y;
  // Two-fold shoulder mode: 4 s^2 c^2 cos(2 phi), peak 1 at 45 deg latitude, zero at the equator.
  const double shoulder = 4.0 * c * c * (x * x - y * y);
  // Four lobes round the equator: s^4 cos(4 phi).
  const double lobes = x * x * x * x - 6.0 * x * x * y * y + y * y * y * y;
  // Egg-like top/bottom asymmetry: Legendre P3(cos theta).
  const double egg = 0.5 * (5.0 * c * c * c - 3.0 * c);
  double r = 1.0 + opt.lobe_amplitude * (1.0 * shoulder + 0.5 * lobes + 0.4 * egg);
  if (c > 0.0 && opt.top_flattening > 0.0) {
    // Superellipse in the meridian plane, exponent p > 2 in the upper half: a squarer, flatter top.
    // Equal to 1 at the equator and the pole, so the two halves meet without a step.
    const double p = 2.0 * (1.0 + opt.top_flattening);
    r /= std::pow(std::pow(std::sqrt(s2), p) + std::pow(c, p), 1.0 / p);
  }
  Vector3d q = r * d;
  const double narrowing = 1.0 - opt.taper * q.z();
  q.x() *= narrowing;
  q.y() *= narrowing;
  return q;
}

Vector3d aabb_extent(const std::vector<Vector3d>& V, Vector3d* lo_out = nullptr) {
  Vector3d lo = V.front(), hi = V.front();
  for (const auto& v : V) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  if (lo_out) *lo_out = lo;
  return hi - lo;
}

/// The clean corm, mm: centred on the z axis, bottom at z = 0, extents exactly dims_mm.
Soup clean_corm(const SynthScanOptions& opt) {
  Soup s = unit_cube_sphere((opt.resolution + 1) / 2);
  for (auto& v : s.V) v = corm_point(v, opt);
  Vector3d lo;
  const Vector3d ext = aabb_extent(s.V, &lo);
  const Vector3d scale = opt.dims_mm.cwiseQuotient(ext);
  const Vector3d centre(lo.x() + 0.5 * ext.x(), lo.y() + 0.5 * ext.y(), lo.z());
  for (auto& v : s.V) v = (v - centre).cwiseProduct(scale);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Artefacts.

std::vector<Vector3d> vertex_normals(const Soup& s) {
  std::vector<Vector3d> n(s.V.size(), Vector3d::Zero());
  for (const auto& f : s.F) {
    const Vector3d& a = s.V[static_cast<std::size_t>(f[0])];
    const Vector3d& b = s.V[static_cast<std::size_t>(f[1])];
    const Vector3d& c = s.V[static_cast<std::size_t>(f[2])];
    const Vector3d w = (b - a).cross(c - a);  // area-weighted
    for (int v : f) n[static_cast<std::size_t>(v)] += w;
  }
  for (auto& v : n) v.normalize();
  return n;
}

double mean_edge_length(const Soup& s) {
  double sum = 0.0;
  for (const auto& f : s.F)
    for (int k = 0; k < 3; ++k)
      sum += (s.V[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])] -
              s.V[static_cast<std::size_t>(f[static_cast<std::size_t>((k + 1) % 3)])])
                 .norm();
  return sum / (3.0 * static_cast<double>(s.F.size()));
}

std::int64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::int64_t>(static_cast<std::uint32_t>(b));
}

Vector3d centroid(const Soup& s, const Face& f) {
  return (s.V[static_cast<std::size_t>(f[0])] + s.V[static_cast<std::size_t>(f[1])] +
          s.V[static_cast<std::size_t>(f[2])]) /
         3.0;
}

/// Unit-radius icosphere, `subdivisions` times split, counter-clockwise seen from outside.
Soup icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Soup s;
  for (const auto& p : std::vector<Vector3d>{{-1, t, 0},
                                             {1, t, 0},
                                             {-1, -t, 0},
                                             {1, -t, 0},
                                             {0, -1, t},
                                             {0, 1, t},
                                             {0, -1, -t},
                                             {0, 1, -t},
                                             {t, 0, -1},
                                             {t, 0, 1},
                                             {-t, 0, -1},
                                             {-t, 0, 1}})
    s.V.push_back(p.normalized());
  s.F = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int it = 0; it < subdivisions; ++it) {
    std::map<std::int64_t, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = edge_key(a, b);
      if (auto m = mid.find(key); m != mid.end()) return m->second;
      const int id = static_cast<int>(s.V.size());
      s.V.push_back((s.V[static_cast<std::size_t>(a)] + s.V[static_cast<std::size_t>(b)]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<Face> next;
    for (const auto& f : s.F) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    s.F = std::move(next);
  }
  // Outward orientation checked rather than trusted to the table above.
  if (closed_mesh_volume(to_mesh(s)) < 0.0)
    for (auto& f : s.F) std::swap(f[1], f[2]);
  return s;
}

/// The artefacts of `opt` applied to a clean surface, one method per artefact in the order the file's
/// rationale gives; counts go to `art`. Faces of the clean surface keep their index while artefacts are
/// added (`removed` and `reserved` are indexed by them), until compacted() drops the holes' faces.
class ArtefactMaker {
 public:
  ArtefactMaker(const Soup& clean, const SynthScanOptions& opt, SynthArtefacts& art)
      : clean_(clean),
        opt_(opt),
        art_(art),
        s_(clean),
        normals_(vertex_normals(clean)),
        edge_(mean_edge_length(clean)),
        dims_(opt.dims_mm),
        max_dim_(dims_.maxCoeff()),
        nF_(s_.F.size()),
        vfaces_(s_.V.size()),
        removed_(nF_, 0),
        reserved_(nF_, 0) {
    // Vertex -> faces and edge -> faces adjacency of the clean surface.
    for (std::size_t f = 0; f < nF_; ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = s_.F[f][static_cast<std::size_t>(k)];
        const int b = s_.F[f][static_cast<std::size_t>((k + 1) % 3)];
        vfaces_[static_cast<std::size_t>(a)].push_back(static_cast<int>(f));
        efaces_[edge_key(a, b)].push_back(static_cast<int>(f));
      }
  }

  /// Noise along the normals (the scanner's range error).
  void add_noise() {
    if (!(opt_.noise_mm > 0.0)) return;
    Rng rng(opt_.seed, kNoise);
    for (std::size_t v = 0; v < s_.V.size(); ++v) s_.V[v] += normals_[v] * (opt_.noise_mm * rng.normal());
  }

  /// Spikes: one vertex pulled out along its normal by a quarter of the largest dimension. Only in the
  /// upper three quarters, so a spike never points down through the scanner table below the corm.
  void add_spikes() {
    Rng rng(opt_.seed, kSpikes);
    std::vector<char> near(s_.V.size(), 0);
    for (int i = 0, tries = 0; i < opt_.spikes && tries < 1000 * (opt_.spikes + 1); ++tries) {
      const auto v = static_cast<std::size_t>(rng.index(static_cast<int>(s_.V.size())));
      if (near[v] || clean_.V[v].z() < 0.25 * dims_.z()) continue;
      s_.V[v] += normals_[v] * (0.25 * max_dim_);
      spike_tips_.push_back(clean_.V[v]);
      for (int f : vfaces_[v]) {
        reserved_[static_cast<std::size_t>(f)] = 1;
        for (int w : s_.F[static_cast<std::size_t>(f)]) near[static_cast<std::size_t>(w)] = 1;
      }
      ++i;
      art_.spikes = i;
    }
  }

  /// Holes: connected patches of faces within a radius of a random seed face, apart from each other
  /// and from the spikes so that each hole stays one hole.
  void add_holes() {
    Rng rng(opt_.seed, kHoles);
    const double radius = opt_.hole_radius * dims_.mean();
    std::vector<Vector3d> centres;
    for (int tries = 0; art_.holes < opt_.holes && tries < 1000 * (opt_.holes + 1); ++tries) {
      const auto seed_face = static_cast<std::size_t>(rng.index(static_cast<int>(nF_)));
      if (removed_[seed_face] || reserved_[seed_face]) continue;
      const Vector3d c = centroid(clean_, clean_.F[seed_face]);
      bool apart = true;
      for (const auto& o : centres) apart = apart && (o - c).norm() > 4.0 * radius;
      for (const auto& o : spike_tips_) apart = apart && (o - c).norm() > 2.0 * radius;
      if (!apart) continue;
      art_.hole_faces_removed += remove_patch(seed_face, c, radius);
      centres.push_back(c);
      ++art_.holes;
    }
  }

  /// Fins: a quad of two triangles standing on an existing edge, which then has three faces.
  void add_fins() {
    Rng rng(opt_.seed, kFins);
    const double height = 1.5 * edge_;
    for (int tries = 0;
         art_.non_manifold_edges < opt_.non_manifold_edges && tries < 1000 * (opt_.non_manifold_edges + 1);
         ++tries) {
      const auto f = static_cast<std::size_t>(rng.index(static_cast<int>(nF_)));
      const int k = rng.index(3);
      const int a = s_.F[f][static_cast<std::size_t>(k)];
      const int b = s_.F[f][static_cast<std::size_t>((k + 1) % 3)];
      const auto& both = efaces_[edge_key(a, b)];
      if (both.size() != 2 || !alive(static_cast<std::size_t>(both[0])) ||
          !alive(static_cast<std::size_t>(both[1])))
        continue;
      const Vector3d up =
          (normals_[static_cast<std::size_t>(a)] + normals_[static_cast<std::size_t>(b)]).normalized();
      const int w1 = static_cast<int>(s_.V.size());
      s_.V.push_back(s_.V[static_cast<std::size_t>(a)] + height * up);
      s_.V.push_back(s_.V[static_cast<std::size_t>(b)] + height * up);
      s_.F.push_back({a, b, w1 + 1});
      s_.F.push_back({a, w1 + 1, w1});
      for (int g : both) reserved_[static_cast<std::size_t>(g)] = 1;
      ++art_.non_manifold_edges;
    }
  }

  /// Duplicate faces (some with their indices rotated: same triangle, different first vertex). Each
  /// face used is reserved, so the flipped faces after them are a disjoint set.
  void add_duplicates() {
    Rng rng(opt_.seed, kDuplicates);
    for (int tries = 0;
         art_.duplicate_faces < opt_.duplicate_faces && tries < 1000 * (opt_.duplicate_faces + 1); ++tries) {
      const auto f = static_cast<std::size_t>(rng.index(static_cast<int>(nF_)));
      if (!alive(f)) continue;
      const Face g = s_.F[f];
      s_.F.push_back(art_.duplicate_faces % 2 == 0 ? g : Face{g[1], g[2], g[0]});
      reserved_[f] = 1;
      ++art_.duplicate_faces;
    }
  }

  void add_flips() {
    Rng rng(opt_.seed, kFlips);
    for (int tries = 0; art_.flipped_faces < opt_.flipped_faces && tries < 1000 * (opt_.flipped_faces + 1);
         ++tries) {
      const auto f = static_cast<std::size_t>(rng.index(static_cast<int>(nF_)));
      if (!alive(f)) continue;
      std::swap(s_.F[f][1], s_.F[f][2]);
      reserved_[f] = 1;
      ++art_.flipped_faces;
    }
  }

  /// The surface without the removed faces and the vertices only they used (a scanner does not keep
  /// them). The kept vertices keep their order, so without holes vertex i of the scan is vertex i of the
  /// clean surface.
  Soup compacted() const {
    Soup out;
    std::vector<int> remap(s_.V.size(), -1);
    std::vector<char> used(s_.V.size(), 0);
    for (std::size_t f = 0; f < s_.F.size(); ++f)
      if (f >= nF_ || !removed_[f])
        for (int v : s_.F[f]) used[static_cast<std::size_t>(v)] = 1;
    for (std::size_t v = 0; v < s_.V.size(); ++v)
      if (used[v]) {
        remap[v] = static_cast<int>(out.V.size());
        out.V.push_back(s_.V[v]);
      }
    for (std::size_t f = 0; f < s_.F.size(); ++f) {
      if (f < nF_ && removed_[f]) continue;
      Face g = s_.F[f];
      for (auto& v : g) v = remap[static_cast<std::size_t>(v)];
      out.F.push_back(g);
    }
    return out;
  }

  /// Islands: alternately a flat piece of scanner table below the corm and a small closed blob of
  /// debris beside it. Each is kept under 1 % of the corm's faces (at resolution >= 32), well under any
  /// sensible island threshold, and placed where it cannot touch the corm.
  void add_islands(Soup& out) const {
    if (opt_.islands <= 0) return;
    Rng rng(opt_.seed, kIslands);
    const double corm_faces = static_cast<double>(nF_);
    const int grid = std::clamp(static_cast<int>(std::sqrt(0.004 * corm_faces)), 1, 8);  // 2 grid^2 faces
    const int blob_subdiv = corm_faces >= 10000.0 ? 1 : 0;                               // 80 or 20 faces
    const Soup blob_unit = icosphere(blob_subdiv);
    const int blobs = opt_.islands / 2;
    for (int k = 0; k < opt_.islands; ++k) {
      const Soup piece = k % 2 == 0 ? table_piece(rng, k, grid) : debris_piece(rng, k, blobs, blob_unit);
      const int base = static_cast<int>(out.V.size());
      out.V.insert(out.V.end(), piece.V.begin(), piece.V.end());
      for (const auto& f : piece.F) out.F.push_back({f[0] + base, f[1] + base, f[2] + base});
      art_.island_faces += static_cast<int>(piece.F.size());
    }
  }

  /// A scanner writes faces in no particular order; nor does this one (Fisher-Yates, own stream).
  void shuffle(Soup& out) const {
    Rng rng(opt_.seed, kShuffle);
    for (std::size_t i = out.F.size(); i > 1; --i)
      std::swap(out.F[i - 1], out.F[static_cast<std::size_t>(rng.index(static_cast<int>(i)))]);
  }

 private:
  bool alive(std::size_t f) const { return !removed_[f] && !reserved_[f]; }

  /// Removes the connected faces round `seed_face` whose centroids lie within `radius` of `c`, sparing
  /// reserved ones; returns how many were removed.
  int remove_patch(std::size_t seed_face, const Vector3d& c, double radius) {
    std::vector<int> queue{static_cast<int>(seed_face)};
    removed_[seed_face] = 1;
    int count = 0;
    while (!queue.empty()) {
      const auto f = static_cast<std::size_t>(queue.back());
      queue.pop_back();
      ++count;
      for (int k = 0; k < 3; ++k) {
        const auto key = edge_key(clean_.F[f][static_cast<std::size_t>(k)],
                                  clean_.F[f][static_cast<std::size_t>((k + 1) % 3)]);
        for (int g : efaces_[key]) {
          const auto gu = static_cast<std::size_t>(g);
          if (removed_[gu] || reserved_[gu]) continue;
          if ((centroid(clean_, clean_.F[gu]) - c).norm() > radius) continue;
          removed_[gu] = 1;
          queue.push_back(g);
        }
      }
    }
    return count;
  }

  /// Table: an open square grid facing up, a few mm below the bottom; successive pieces lower.
  Soup table_piece(Rng& rng, int k, int grid) const {
    Soup piece;
    const double side = 0.3 * dims_.x();
    const double z = -0.03 * dims_.z() * (1.0 + 0.5 * (k / 2));
    const Vector3d o(rng.uniform(-0.15, 0.15) * dims_.x() - side / 2,
                     rng.uniform(-0.15, 0.15) * dims_.y() - side / 2, z);
    for (int i = 0; i <= grid; ++i)
      for (int j = 0; j <= grid; ++j) piece.V.push_back(o + Vector3d(side * i / grid, side * j / grid, 0.0));
    for (int i = 0; i < grid; ++i)
      for (int j = 0; j < grid; ++j) {
        const int v00 = i * (grid + 1) + j, v10 = v00 + grid + 1;
        piece.F.push_back({v00, v10, v10 + 1});
        piece.F.push_back({v00, v10 + 1, v00 + 1});
      }
    return piece;
  }

  /// Debris: a small closed blob outside the corm's bounding box, spread round the corm.
  Soup debris_piece(Rng& rng, int k, int blobs, const Soup& blob_unit) const {
    const double r = 0.035 * dims_.x();
    const double az = 2.0 * std::numbers::pi * ((k / 2) + rng.uniform(0.0, 0.5)) / blobs;
    const double dist = 0.5 * std::hypot(dims_.x(), dims_.y()) + 2.0 * r;
    const Vector3d c(dist * std::cos(az), dist * std::sin(az), rng.uniform(0.1, 0.9) * dims_.z());
    Soup piece = blob_unit;
    for (auto& v : piece.V) v = c + r * v;
    return piece;
  }

  const Soup& clean_;
  const SynthScanOptions& opt_;
  SynthArtefacts& art_;
  Soup s_;  ///< the surface being damaged
  const std::vector<Vector3d> normals_;
  const double edge_;
  const Vector3d dims_;
  const double max_dim_;
  const std::size_t nF_;  ///< faces of the clean surface
  std::vector<std::vector<int>> vfaces_;
  std::unordered_map<std::int64_t, std::vector<int>> efaces_;
  std::vector<char> removed_;   ///< deleted by a hole
  std::vector<char> reserved_;  ///< next to a spike or a fin: other artefacts keep off
  std::vector<Vector3d> spike_tips_;
};

/// Applies every artefact of `opt` to the clean surface; counts go to `art`.
Soup with_artefacts(const Soup& clean, const SynthScanOptions& opt, SynthArtefacts& art) {
  ArtefactMaker m(clean, opt, art);
  m.add_noise();
  m.add_spikes();
  m.add_holes();
  m.add_fins();
  m.add_duplicates();
  m.add_flips();
  Soup out = m.compacted();
  m.add_islands(out);
  m.shuffle(out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Writers (millimetres).

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

/// Millimetres in the text formats: six decimals (a micrometre's thousandth), fixed point.
std::string fmt_mm(double v) { return support::format_number("%.6f", v); }

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}
void put_f32(std::string& out, double v) {
  put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}

Vector3d face_normal(const builder::TriMesh& m, Index f) {
  const Vector3d a = m.V.row(m.F(f, 0)).transpose();
  const Vector3d b = m.V.row(m.F(f, 1)).transpose();
  const Vector3d c = m.V.row(m.F(f, 2)).transpose();
  const Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0.0 ? Vector3d(n / len) : Vector3d::Zero();
}

constexpr const char* kBanner = "SYNTHETIC corm scan (plantdem synth-scan), mm, not a real taro";

std::string binary_stl(const builder::TriMesh& m) {
  std::string out;
  out.reserve(84 + 50 * static_cast<std::size_t>(m.F.rows()));
  // The 80-byte header must not begin with "solid", or readers take the file for ascii.
  std::string header(kBanner);
  header.resize(80, ' ');
  out += header;
  put_u32(out, static_cast<std::uint32_t>(m.F.rows()));
  for (Index f = 0; f < m.F.rows(); ++f) {
    const Vector3d n = face_normal(m, f);
    for (int k = 0; k < 3; ++k) put_f32(out, n[k]);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) put_f32(out, m.V(m.F(f, j), k));
    out.push_back('\0');
    out.push_back('\0');
  }
  return out;
}

std::string ascii_stl(const builder::TriMesh& m) {
  std::string out = "solid synthetic_corm\n";
  for (Index f = 0; f < m.F.rows(); ++f) {
    const Vector3d n = face_normal(m, f);
    out +=
        "  facet normal " + fmt_mm(n.x()) + " " + fmt_mm(n.y()) + " " + fmt_mm(n.z()) + "\n    outer loop\n";
    for (int j = 0; j < 3; ++j) {
      const Index v = m.F(f, j);
      out += "      vertex " + fmt_mm(m.V(v, 0)) + " " + fmt_mm(m.V(v, 1)) + " " + fmt_mm(m.V(v, 2)) + "\n";
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid synthetic_corm\n";
  return out;
}

std::string vertex_line(const builder::TriMesh& m, Index v) {
  return fmt_mm(m.V(v, 0)) + " " + fmt_mm(m.V(v, 1)) + " " + fmt_mm(m.V(v, 2));
}

std::string ascii_ply(const builder::TriMesh& m) {
  std::string out = "ply\nformat ascii 1.0\ncomment " + std::string(kBanner) + "\n";
  out += "element vertex " + std::to_string(m.V.rows()) +
         "\nproperty float x\nproperty float y\nproperty float z\n";
  out +=
      "element face " + std::to_string(m.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Index v = 0; v < m.V.rows(); ++v) out += vertex_line(m, v) + "\n";
  for (Index f = 0; f < m.F.rows(); ++f)
    out += "3 " + std::to_string(m.F(f, 0)) + " " + std::to_string(m.F(f, 1)) + " " +
           std::to_string(m.F(f, 2)) + "\n";
  return out;
}

std::string obj(const builder::TriMesh& m) {
  std::string out = "# " + std::string(kBanner) + "\n";
  for (Index v = 0; v < m.V.rows(); ++v) out += "v " + vertex_line(m, v) + "\n";
  for (Index f = 0; f < m.F.rows(); ++f)
    out += "f " + std::to_string(m.F(f, 0) + 1) + " " + std::to_string(m.F(f, 1) + 1) + " " +
           std::to_string(m.F(f, 2) + 1) + "\n";
  return out;
}

// OFF has no comment syntax every reader accepts; the sidecar says the file is synthetic.
std::string off(const builder::TriMesh& m) {
  std::string out = "OFF\n" + std::to_string(m.V.rows()) + " " + std::to_string(m.F.rows()) + " 0\n";
  for (Index v = 0; v < m.V.rows(); ++v) out += vertex_line(m, v) + "\n";
  for (Index f = 0; f < m.F.rows(); ++f)
    out += "3 " + std::to_string(m.F(f, 0)) + " " + std::to_string(m.F(f, 1)) + " " +
           std::to_string(m.F(f, 2)) + "\n";
  return out;
}

// Plain "x y z" lines, no header or comment: .xyz readers differ on both; the sidecar says synthetic.
std::string xyz(const builder::TriMesh& m) {
  std::string out;
  for (Index v = 0; v < m.V.rows(); ++v) out += vertex_line(m, v) + "\n";
  return out;
}

void write_bytes(const std::filesystem::path& tmp, const std::string& bytes,
                 const std::filesystem::path& shown) {
  std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  os.close();
  if (!os)
    throw InputError(shown.string(), "could not write the scan",
                     "check the folder is writable and has space");
}

void check_count(const char* option, int value, int max) {
  if (value < 0 || value > max)
    throw InputError(option,
                     "must be between 0 and " + std::to_string(max) + ", got " + std::to_string(value),
                     "pass a count in that range");
}

void check_range(const char* option, double value, double lo, double hi, const char* unit) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "must be between %g and %g%s, got %g", lo, hi, unit, value);
    throw InputError(option, buf, "pass a value in that range");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Eigen::Vector3d corm_preset_dims_mm(const std::string& name) {
  // The paper's corm sizes (length x width x height, mm). Its mother corm is listed 64.26 x 64.46:
  // the longer horizontal extent goes on x here (length >= width), so it is 64.46 x 64.26.
  if (name == "mother") return {64.46, 64.26, 83.01};
  if (name == "sister1") return {32.06, 29.01, 40.85};
  if (name == "sister2") return {27.44, 25.62, 31.74};
  throw InputError("--preset", "unknown corm preset '" + name + "'", "use mother, sister1 or sister2");
}

void validate(const SynthScanOptions& opt) {
  const Vector3d& d = opt.dims_mm;
  if (!d.allFinite() || d.minCoeff() <= 0.0)
    throw InputError("--dims", "every dimension must be a positive number of mm",
                     "pass e.g. --dims 64.46,64.26,83.01");
  if (d.x() < d.y())
    throw InputError("--dims",
                     "length " + support::format_number("%g", d.x()) + " mm < width " +
                         support::format_number("%g", d.y()) + " mm",
                     "give the longer horizontal extent first (x is the length)");
  if (d.z() < d.x())
    throw InputError("--dims",
                     "height " + support::format_number("%g", d.z()) + " mm is not the largest dimension",
                     "give L,W,H with H >= L >= W (a corm's height is its principal z axis)");
  if (opt.resolution < 8 || opt.resolution > 2000)
    throw InputError("--resolution", "must be between 8 and 2000, got " + std::to_string(opt.resolution),
                     "about 3 res^2 faces: 96 gives 27,648");
  check_range("--lobes", opt.lobe_amplitude, 0.0, 0.25, "");
  check_range("--top-flattening", opt.top_flattening, 0.0, 2.0, "");
  check_range("--taper", opt.taper, 0.0, 0.5, "");
  // Beyond 5 % of the smallest dimension the noise, not the corm, shapes the surface.
  check_range("--noise", opt.noise_mm, 0.0, 0.05 * d.minCoeff(), " mm (5 % of the smallest dimension)");
  check_count("--holes", opt.holes, 50);
  // Up to a fifth of the mean dimension: a larger "hole" removes a side of the corm, not a shadow.
  check_range("--hole-size", opt.hole_radius, 0.0, 0.2, "");
  check_count("--spikes", opt.spikes, 100);
  check_count("--islands", opt.islands, 20);
  check_count("--duplicates", opt.duplicate_faces, 100000);
  check_count("--flipped", opt.flipped_faces, 100000);
  check_count("--non-manifold", opt.non_manifold_edges, 1000);
}

double closed_mesh_volume(const builder::TriMesh& mesh) {
  double six_v = 0.0;
  for (Index f = 0; f < mesh.F.rows(); ++f) {
    const Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose();
    const Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose();
    const Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose();
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

SynthScan make_synthetic_corm(const SynthScanOptions& opt) {
  validate(opt);
  const Soup clean = clean_corm(opt);
  SynthScan scan;
  scan.clean = to_mesh(clean);
  scan.true_volume_mm3 = closed_mesh_volume(scan.clean);
  scan.true_dims_mm = aabb_extent(clean.V);
  const Soup raw = with_artefacts(clean, opt, scan.artefacts);
  // Every artefact the caller asked for must be there, or the truth sidecar would overstate them.
  const std::pair<const char*, std::pair<int, int>> asked[] = {
      {"--holes", {opt.holes, scan.artefacts.holes}},
      {"--spikes", {opt.spikes, scan.artefacts.spikes}},
      {"--non-manifold", {opt.non_manifold_edges, scan.artefacts.non_manifold_edges}},
      {"--duplicates", {opt.duplicate_faces, scan.artefacts.duplicate_faces}},
      {"--flipped", {opt.flipped_faces, scan.artefacts.flipped_faces}}};
  for (const auto& [option, counts] : asked)
    if (counts.first != counts.second)
      throw InputError(option,
                       "only " + std::to_string(counts.second) + " of " + std::to_string(counts.first) +
                           " fit on a surface of " + std::to_string(clean.F.size()) + " faces",
                       "ask for fewer or raise --resolution");
  scan.mesh = to_mesh(raw);
  return scan;
}

namespace {

/// The scan in the format its extension names; `format` is set to that format's name for the truth.
std::string encoded_scan(const std::filesystem::path& file, const SynthScan& scan,
                         const SynthScanOptions& opt, std::string& format) {
  const std::string ext = lower_extension(file);
  if (ext == ".stl") {
    format = opt.ascii_stl ? "stl-ascii" : "stl-binary";
    return opt.ascii_stl ? ascii_stl(scan.mesh) : binary_stl(scan.mesh);
  }
  if (ext == ".ply") {
    format = "ply-ascii";
    return ascii_ply(scan.mesh);
  }
  if (ext == ".obj") {
    format = "obj";
    return obj(scan.mesh);
  }
  if (ext == ".off") {
    format = "off";
    return off(scan.mesh);
  }
  if (ext == ".xyz") {
    format = "xyz-points";
    return xyz(scan.mesh);
  }
  throw InputError(file.string(), "unknown scan format '" + ext + "'", "use .stl, .ply, .obj, .off or .xyz");
}

/// The sidecar FILE.truth.json: what the scan is, its truth, its artefacts and the options that made it.
nlohmann::json truth_json(const std::filesystem::path& file, const std::string& format, const SynthScan& scan,
                          const SynthScanOptions& opt) {
  using nlohmann::json;
  const auto& d = opt.dims_mm;
  json truth;
  truth["synthetic"] = true;
  truth["description"] =
      "SYNTHETIC corm scan made by plantdem synth-scan: a lobed corm-like surface with scanner artefacts, "
      "not a real taro. The truth is the clean closed surface before noise and artefacts.";
  truth["file"] = file.filename().string();
  truth["format"] = format;
  truth["units"] = "mm";
  truth["true_volume_mm3"] = scan.true_volume_mm3;
  truth["true_dims_mm"] = {scan.true_dims_mm.x(), scan.true_dims_mm.y(), scan.true_dims_mm.z()};
  truth["truth_method"] =
      "volume by the divergence theorem and axis-aligned extents (x length, y width, z height) of the clean "
      "closed polyhedron; it is mirror-symmetric about x = 0 and y = 0, so these are principal-frame extents";
  truth["vertex_count"] = scan.mesh.V.rows();
  truth["face_count"] = format == "xyz-points" ? Index{0} : scan.mesh.F.rows();
  truth["clean_face_count"] = scan.clean.F.rows();
  const auto& a = scan.artefacts;
  truth["artefacts"] = {{"holes", a.holes},
                        {"hole_faces_removed", a.hole_faces_removed},
                        {"spikes", a.spikes},
                        {"islands", opt.islands},
                        {"island_faces", a.island_faces},
                        {"duplicate_faces", a.duplicate_faces},
                        {"flipped_faces", a.flipped_faces},
                        {"non_manifold_edges", a.non_manifold_edges},
                        {"noise_mm", opt.noise_mm}};
  truth["options"] = {{"dims_mm", {d.x(), d.y(), d.z()}},
                      {"seed", opt.seed},
                      {"resolution", opt.resolution},
                      {"lobe_amplitude", opt.lobe_amplitude},
                      {"top_flattening", opt.top_flattening},
                      {"taper", opt.taper},
                      {"noise_mm", opt.noise_mm},
                      {"holes", opt.holes},
                      {"hole_radius", opt.hole_radius},
                      {"spikes", opt.spikes},
                      {"islands", opt.islands},
                      {"duplicate_faces", opt.duplicate_faces},
                      {"flipped_faces", opt.flipped_faces},
                      {"non_manifold_edges", opt.non_manifold_edges},
                      {"ascii_stl", opt.ascii_stl}};
  truth["generator"] = {{"name", "plantdem synth-scan"}, {"version", kVersion}};
  return truth;
}

}  // namespace

void write_synthetic_scan(const std::filesystem::path& file, const SynthScan& scan,
                          const SynthScanOptions& opt) {
  std::string format;
  const std::string bytes = encoded_scan(file, scan, opt, format);
  std::filesystem::path sidecar = file;
  sidecar += ".truth.json";
  const std::string truth_text = truth_json(file, format, scan, opt).dump(2) + "\n";
  // The sidecar is renamed into place once the scan's temporary is complete, and the scan is renamed
  // last: a failure anywhere leaves no new scan without its truth.
  write_atomically(file, [&](const std::filesystem::path& tmp) {
    write_bytes(tmp, bytes, file);
    write_text_atomically(sidecar, truth_text);
  });
}

}  // namespace plantdem::synthetic
