// Multi-sphere filling ("fast filling") and its quality measures.
//
// Rationale.
// 1. Distance field. OpenVDB's mesh-to-volume conversion (Museth, "VDB: High-resolution sparse volumes
//    with dynamic topology", ACM TOG 32(3), 2013) gives the sign everywhere (by a flood fill: it needs
//    a closed surface, not a consistent orientation) and the closest triangle in a narrow band. The
//    interior distances come from a vector distance transform seeded with those exact closest points
//    (dense_field below), on a dense box around the mesh: the greedy loop touches every interior voxel
//    many times and a flat array is what makes that cheap.
// 2. Candidates. Every inscribed ball is contained in a maximal one, and the centres of the maximal
//    balls form the medial axis (Blum 1967), where the distance field has a kink: its gradient, taken
//    by central differences across the kink, is shorter than 1 (|grad d| = cos(alpha/2) for two
//    nearest surface points seen at angle alpha). Voxels with |grad d| below kMedialGradient are the
//    candidate centres: a few thousand instead of the whole interior, yet for an inscribed ball off
//    the axis there is a candidate whose ball (nearly) contains it, so little is lost.
// 3. Greedy choice. Each step places the candidate ball covering the most interior voxels not yet
//    covered (radius = distance at the centre x (1 + overshoot), never below min_radius). The covered
//    volume is a monotone submodular set function, so the gain of a candidate can only fall as balls
//    are added: the lazy greedy of Minoux ("Accelerated greedy algorithms for maximizing submodular
//    set functions", 1978) re-evaluates only the candidates that reach the top of a max-heap of stale
//    gains, and the result is the same as re-evaluating all of them. A gain is counted in O(r^2): per
//    grid row, the ball is one x-span and a prefix sum of uncovered voxels per row gives its count;
//    placing a ball rebuilds only the rows it crosses.
// 4. Quality. Volumes are voxel counts on one grid (voxel centres inside the surface, inside a ball),
//    so coverage and the outside fraction share their discretization and 1 voxel ~ h^3.
//
// Determinism: OpenVDB keeps the lowest triangle index on exact distance ties whatever the thread
// split, gains are integer voxel counts and ties go to the candidate first in grid order, so the same
// mesh and options give the same spheres on any number of threads.
#include "builder/sphere_fill.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <queue>
#include <string>

#include "solver/error.hpp"

namespace plantdem::builder {
namespace {

/// Central-difference gradient length below which a voxel counts as medial (see point 2 above): a
/// kink between nearest surface points seen at 36 degrees or more (cos 18 deg = 0.951); smooth regions
/// give 1 - O(h^2 / R^2). Measured on the corm-sized ellipsoid (58 spheres, extent / 120): 0.95 keeps
/// the coverage of using every interior voxel as a candidate (0.998) at a fifteenth of the time; 0.9
/// gave 0.9975, losing the thin tips of the medial axis that hold the balls reaching into the ends.
constexpr double kMedialGradient = 0.95;

/// Default voxel size: this many voxels along the largest extent (header: extent / 120).
constexpr double kVoxelsPerExtent = 120.0;
/// Default minimum radius in voxels (header: 0 chooses 4 voxels).
constexpr double kDefaultMinRadiusVoxels = 4.0;
/// Narrow band of the OpenVDB distance field on either side of the surface, voxels: enough for the
/// central differences next to the surface and to seed the interior transform; beyond it outside
/// voxels only carry their sign.
constexpr float kBandVoxels = 2.0f;
/// Refuse grids above this many voxels (a voxel size far too small for the mesh).
constexpr std::int64_t kMaxVoxels = 400'000'000;

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

/// A signed distance field on a dense box, voxel (i, j, k) centred at origin + h (i, j, k).
struct DenseField {
  int nx = 0, ny = 0, nz = 0;
  double h = 0.0;             ///< m
  Eigen::Vector3d origin;     ///< m, centre of voxel (0, 0, 0)
  std::vector<float> phi;     ///< m, negative inside
  std::int64_t interior = 0;  ///< number of voxels with phi < 0

  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
  }
  std::size_t row(int j, int k) const {
    return static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k);
  }
};

void check_mesh(const TriMesh& mesh) {
  if (mesh.F.rows() == 0 || mesh.V.rows() < 4)
    throw StageError("fill", "the mesh has no faces: a closed surface is needed to fill");
  if (!mesh.V.allFinite()) throw StageError("fill", "the mesh has non-finite vertex coordinates");
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows())
    throw StageError("fill", "the mesh has face indices outside its vertex list");
}

double default_voxel_size(const TriMesh& mesh) {
  const double ext = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff();
  if (!(ext > 0.0)) throw StageError("fill", "the mesh has zero extent");
  return ext / kVoxelsPerExtent;
}

/// The mesh as OpenVDB's mesh-to-volume converter reads it: vertices in the grid's index space
/// (voxel units, relative to `shift`), in double precision.
class IndexSpaceMesh {
 public:
  IndexSpaceMesh(const TriMesh& mesh, const Eigen::Vector3d& shift, double h)
      : F_(mesh.F), V_((mesh.V.rowwise() - shift.transpose()) / h) {}
  std::size_t polygonCount() const { return static_cast<std::size_t>(F_.rows()); }
  std::size_t pointCount() const { return static_cast<std::size_t>(V_.rows()); }
  std::size_t vertexCount(std::size_t) const { return 3; }
  void getIndexSpacePoint(std::size_t n, std::size_t v, openvdb::Vec3d& pos) const {
    const Eigen::Index p = F_(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(v));
    pos = openvdb::Vec3d(V_(p, 0), V_(p, 1), V_(p, 2));
  }
  Eigen::Vector3d vertex(std::size_t n, int v) const {
    return V_.row(F_(static_cast<Eigen::Index>(n), v)).transpose();
  }

 private:
  const Eigen::MatrixX3i& F_;
  Eigen::MatrixX3d V_;
};

/// Closest point to p on triangle (a, b, c), by the Voronoi regions of its vertices, edges and face
/// (Ericson, "Real-Time Collision Detection", 2005, section 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) return a;  // degenerate triangle: any vertex is as good
  return a + (vb / denom) * ab + (vc / denom) * ac;
}

/// Per voxel of the dense box, what the vector distance transform carries: the closest surface point
/// found so far (dense-box index coordinates), its squared distance in voxel units (kUnknown: none
/// yet), and the sign OpenVDB gave the voxel.
struct ClosestPoints {
  std::vector<Eigen::Vector3f> cp;
  std::vector<float> d2;
  std::vector<std::uint8_t> inside;
};
constexpr float kUnknown = std::numeric_limits<float>::infinity();

/// The dense box of voxels of size h over [lo, hi] grown by `pad` (m), in OpenVDB's index space
/// relative to `shift`; `first_voxel` gets the index-space coordinates of the box's voxel (0, 0, 0).
/// phi is all zeros.
DenseField dense_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& shift,
                     double h, double pad, Eigen::Vector3i& first_voxel) {
  // OpenVDB puts voxel centres at integer index coordinates: world = h * ijk + shift.
  const auto first = [&](double x) { return static_cast<int>(std::floor(x / h)); };
  const auto last = [&](double x) { return static_cast<int>(std::ceil(x / h)); };
  const Eigen::Vector3d a = lo - shift - Eigen::Vector3d::Constant(pad);
  const Eigen::Vector3d b = hi - shift + Eigen::Vector3d::Constant(pad);
  const int i0 = first(a.x()) - 1, j0 = first(a.y()) - 1, k0 = first(a.z()) - 1;
  DenseField f;
  f.h = h;
  f.nx = last(b.x()) + 2 - i0;
  f.ny = last(b.y()) + 2 - j0;
  f.nz = last(b.z()) + 2 - k0;
  const std::int64_t total = static_cast<std::int64_t>(f.nx) * f.ny * f.nz;
  if (total > kMaxVoxels)
    throw StageError("fill", "voxel size " + std::to_string(h) + " m gives " + std::to_string(total) +
                                 " voxels; choose a larger voxel size");
  f.origin = shift + h * Eigen::Vector3d(i0, j0, k0);
  f.phi.assign(static_cast<std::size_t>(total), 0.0f);
  first_voxel = Eigen::Vector3i(i0, j0, k0);
  return f;
}

/// Every voxel's sign from OpenVDB's grid and, with `with_distance`, the exact closest point of the
/// band voxels from their closest triangle.
ClosestPoints seed_from_band(const DenseField& f, const openvdb::FloatGrid& grid,
                             const openvdb::Int32Grid& closest_tri, const IndexSpaceMesh& ism,
                             const Eigen::Vector3i& first_voxel, bool with_distance) {
  const int i0 = first_voxel.x(), j0 = first_voxel.y(), k0 = first_voxel.z();
  const std::size_t n = f.phi.size();
  ClosestPoints c;
  c.cp.assign(n, Eigen::Vector3f::Zero());
  c.d2.assign(n, kUnknown);
  c.inside.assign(n, 0);
  const Eigen::Vector3d to_box(-i0, -j0, -k0);
  const auto acc = grid.getConstAccessor();
  const auto tri_acc = closest_tri.getConstAccessor();
  for (int k = 0; k < f.nz; ++k)
    for (int j = 0; j < f.ny; ++j)
      for (int i = 0; i < f.nx; ++i) {
        const openvdb::Coord ijk(i0 + i, j0 + j, k0 + k);
        const std::size_t v = f.index(i, j, k);
        float value = 0.0f;
        const bool in_band = acc.probeValue(ijk, value);
        c.inside[v] = value < 0.0f ? 1 : 0;
        if (!in_band || !with_distance) continue;
        const std::int32_t t = tri_acc.getValue(ijk);
        if (t < 0) continue;
        const auto tn = static_cast<std::size_t>(t);
        const Eigen::Vector3d p(ijk.x(), ijk.y(), ijk.z());
        const Eigen::Vector3d q =
            closest_on_triangle(p, ism.vertex(tn, 0), ism.vertex(tn, 1), ism.vertex(tn, 2));
        c.cp[v] = (q + to_box).cast<float>();
        c.d2[v] = static_cast<float>((q - p).squaredNorm());
      }
  return c;
}

/// The raster sweeps of the vector distance transform over the interior voxels (see dense_field): the
/// slices forward then backward, each taking from the previous slice and then sweeping its rows and
/// columns both ways. Only interior voxels need a distance (candidates and gradients); outside the band
/// the sign is all the quality measure reads.
void sweep_interior(const DenseField& f, ClosestPoints& c) {
  auto& cp = c.cp;
  auto& d2 = c.d2;
  const auto& inside = c.inside;
  const auto relax = [&](std::size_t v, const Eigen::Vector3f& p, std::size_t from) {
    if (d2[from] == kUnknown) return;
    const float e = (p - cp[from]).squaredNorm();
    if (e < d2[v]) {
      d2[v] = e;
      cp[v] = cp[from];
    }
  };
  const auto sx = static_cast<std::ptrdiff_t>(1), sy = static_cast<std::ptrdiff_t>(f.nx),
             sz = static_cast<std::ptrdiff_t>(f.nx) * f.ny;
  const auto at = [](std::size_t v, std::ptrdiff_t off) {
    return static_cast<std::size_t>(static_cast<std::ptrdiff_t>(v) + off);
  };
  for (const int dir : {+1, -1}) {
    const int kb = dir > 0 ? 1 : f.nz - 2, ke = dir > 0 ? f.nz - 1 : 0;
    for (int k = kb; k != ke; k += dir) {
      // From the previous slice: its 9 neighbours.
      for (int j = 1; j < f.ny - 1; ++j)
        for (int i = 1; i < f.nx - 1; ++i) {
          const std::size_t v = f.index(i, j, k);
          if (!inside[v]) continue;
          const Eigen::Vector3f p(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) relax(v, p, at(v, -dir * sz + dj * sy + di * sx));
        }
      // Within the slice: rows forward then backward, columns up then down.
      for (const int jdir : {+1, -1}) {
        const int jb = jdir > 0 ? 1 : f.ny - 2, je = jdir > 0 ? f.ny - 1 : 0;
        for (int j = jb; j != je; j += jdir) {
          for (int i = 1; i < f.nx - 1; ++i) {
            const std::size_t v = f.index(i, j, k);
            if (!inside[v]) continue;
            const Eigen::Vector3f p(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
            for (int di = -1; di <= 1; ++di) relax(v, p, at(v, -jdir * sy + di * sx));
            relax(v, p, at(v, -sx));
          }
          for (int i = f.nx - 2; i >= 1; --i) {
            const std::size_t v = f.index(i, j, k);
            if (!inside[v]) continue;
            relax(v, Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k)),
                  at(v, sx));
          }
        }
      }
    }
  }
}

/// phi from the closest points (m, negative inside), and the interior voxel count.
void store_phi(DenseField& f, const ClosestPoints& c) {
  std::int64_t interior = 0;
  const float background = static_cast<float>(kBandVoxels * f.h);
  for (std::size_t v = 0; v < f.phi.size(); ++v) {
    if (c.inside[v]) {
      ++interior;
      // An interior voxel no sweep reached would be a cavity without band voxels: cannot happen on a
      // grid that resolves the surface, but keep the sign right if it does.
      f.phi[v] = c.d2[v] == kUnknown ? -background
                                     : -static_cast<float>(std::sqrt(static_cast<double>(c.d2[v])) * f.h);
    } else {
      f.phi[v] = c.d2[v] == kUnknown ? background
                                     : static_cast<float>(std::sqrt(static_cast<double>(c.d2[v])) * f.h);
    }
  }
  f.interior = interior;
}

/// Distance field of the mesh on voxels of size h over its bounding box grown by `pad` (m); with
/// `with_distance` false only the sign is kept (phi = -+ band width), which is all a quality measure
/// reads.
///
/// OpenVDB computes the sign everywhere and, in a narrow band, the closest triangle of each voxel.
/// Asking it for the distance deep inside as well costs several times the narrow band (it grows the
/// band one voxel layer per pass), so the interior is done here instead: every voxel inherits the
/// closest surface point of a neighbour when that point is nearer (the vector distance transform of
/// Danielsson, "Euclidean distance mapping", CGIP 14, 1980, in its 3-D raster form: two passes over
/// the slices, each with forward and backward sweeps of rows and columns). The points are exact
/// surface points, so the distance never falls below the true one and equals it except where the
/// nearest point's information cannot travel through the 26-neighbourhood (rare, sub-voxel errors).
DenseField dense_field(const TriMesh& mesh, double h, double pad, bool with_distance) {
  init_openvdb();
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.V.colwise().maxCoeff().transpose();
  // Index space relative to the box centre: a scan in machine coordinates far from the origin keeps
  // its detail, and index coordinates stay small.
  const Eigen::Vector3d shift = 0.5 * (lo + hi);
  const IndexSpaceMesh ism(mesh, shift, h);
  const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
  const openvdb::Int32Grid::Ptr closest_tri = openvdb::Int32Grid::create(-1);
  const openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
      ism, *xform, kBandVoxels, kBandVoxels, 0, closest_tri.get());

  Eigen::Vector3i first_voxel;
  DenseField f = dense_box(lo, hi, shift, h, pad, first_voxel);
  ClosestPoints c = seed_from_band(f, *grid, *closest_tri, ism, first_voxel, with_distance);
  if (with_distance) sweep_interior(f, c);
  store_phi(f, c);
  return f;
}

/// Visit the grid rows a ball crosses: fn(j, k, i_first, i_last) with voxel centres in the ball
/// (|x - c| <= r) and indices clipped to the grid. c and r in voxel units of the field.
template <class Fn>
void for_each_span(const DenseField& f, const Eigen::Vector3d& c, double r, Fn&& fn) {
  const int k_lo = std::max(0, static_cast<int>(std::ceil(c.z() - r)));
  const int k_hi = std::min(f.nz - 1, static_cast<int>(std::floor(c.z() + r)));
  for (int k = k_lo; k <= k_hi; ++k) {
    const double dz = k - c.z();
    const double rz2 = r * r - dz * dz;
    if (rz2 < 0.0) continue;
    const double rz = std::sqrt(rz2);
    const int j_lo = std::max(0, static_cast<int>(std::ceil(c.y() - rz)));
    const int j_hi = std::min(f.ny - 1, static_cast<int>(std::floor(c.y() + rz)));
    for (int j = j_lo; j <= j_hi; ++j) {
      const double dy = j - c.y();
      const double ry2 = rz2 - dy * dy;
      if (ry2 < 0.0) continue;
      const double ry = std::sqrt(ry2);
      const int i_lo = std::max(0, static_cast<int>(std::ceil(c.x() - ry)));
      const int i_hi = std::min(f.nx - 1, static_cast<int>(std::floor(c.x() + ry)));
      if (i_lo <= i_hi) fn(j, k, i_lo, i_hi);
    }
  }
}

/// A surface sample: point and the area it stands for (m, m^2).
struct SurfaceSample {
  Eigen::Vector3d p;
  double w;
};

/// Area-weighted samples: each triangle is split into m^2 congruent sub-triangles (m = longest edge /
/// spacing, rounded up) and each sub-triangle contributes its centroid with its area, so large and
/// small triangles are sampled at the same density and no region is over-counted.
std::vector<SurfaceSample> surface_samples(const TriMesh& mesh, double spacing) {
  std::vector<SurfaceSample> out;
  out.reserve(static_cast<std::size_t>(mesh.F.rows()));
  for (Eigen::Index t = 0; t < mesh.F.rows(); ++t) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)).transpose();
    const Eigen::Vector3d b = mesh.V.row(mesh.F(t, 1)).transpose();
    const Eigen::Vector3d c = mesh.V.row(mesh.F(t, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!(area > 0.0)) continue;
    const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int m = std::clamp(static_cast<int>(std::ceil(edge / spacing)), 1, 256);
    const double w = area / (static_cast<double>(m) * m);
    const Eigen::Vector3d du = (b - a) / m, dv = (c - a) / m;
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        out.push_back({a + (i + 1.0 / 3.0) * du + (j + 1.0 / 3.0) * dv, w});  // upward sub-triangle
        if (i + j < m - 1) out.push_back({a + (i + 2.0 / 3.0) * du + (j + 2.0 / 3.0) * dv, w});
      }
  }
  return out;
}

/// Quality of `spheres` against the mesh whose field is `f` (see FillQuality). The gap of a surface
/// point p is max(0, min_i(|p - c_i| - r_i)): how far p is from the nearest sphere surface, 0 when a
/// sphere reaches p; mean and 95th percentile are weighted by the area each sample stands for.
FillQuality quality_on_field(const TriMesh& mesh, const DenseField& f,
                             const std::vector<TemplateSphere>& spheres) {
  FillQuality q;
  if (f.interior == 0) return q;
  std::vector<std::uint8_t> in_union(f.phi.size(), 0);
  for (const auto& s : spheres) {
    const Eigen::Vector3d c = (s.center - f.origin) / f.h;
    for_each_span(f, c, s.radius / f.h, [&](int j, int k, int i0, int i1) {
      std::fill_n(in_union.begin() + static_cast<std::ptrdiff_t>(f.index(i0, j, k)), i1 - i0 + 1, 1);
    });
  }
  std::int64_t inside = 0, outside = 0;
  for (std::size_t v = 0; v < f.phi.size(); ++v) {
    if (!in_union[v]) continue;
    (f.phi[v] < 0.0f ? inside : outside) += 1;
  }
  const double n_in = static_cast<double>(f.interior);
  q.coverage = static_cast<double>(inside) / n_in;
  q.outside_fraction = static_cast<double>(outside) / n_in;
  q.union_volume_ratio = static_cast<double>(inside + outside) / n_in;

  // Samples about a voxel apart: finer would not change the statistics at the grid's resolution.
  const std::vector<SurfaceSample> samples = surface_samples(mesh, f.h);
  if (samples.empty() || spheres.empty()) return q;
  std::vector<std::pair<double, double>> gap(samples.size());  // (gap, weight)
  const auto n = static_cast<std::ptrdiff_t>(samples.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t s = 0; s < n; ++s) {
    const auto& smp = samples[static_cast<std::size_t>(s)];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& sp : spheres) best = std::min(best, (smp.p - sp.center).norm() - sp.radius);
    gap[static_cast<std::size_t>(s)] = {std::max(0.0, best), smp.w};
  }
  double wsum = 0.0, gsum = 0.0;
  for (const auto& [g, w] : gap) {
    wsum += w;
    gsum += g * w;
  }
  q.gap_mean = gsum / wsum;
  std::sort(gap.begin(), gap.end());
  double acc = 0.0;
  q.gap_p95 = gap.back().first;
  for (const auto& [g, w] : gap) {
    acc += w;
    if (acc >= 0.95 * wsum) {
      q.gap_p95 = g;
      break;
    }
  }
  return q;
}

/// Uncovered interior voxels with a prefix sum per grid row, for O(r^2) gains (point 3 above).
class Coverage {
 public:
  explicit Coverage(const DenseField& f)
      : f_(f),
        open_(f.phi.size()),
        prefix_(static_cast<std::size_t>(f.nx + 1) * static_cast<std::size_t>(f.ny) *
                static_cast<std::size_t>(f.nz)) {
    for (std::size_t v = 0; v < f.phi.size(); ++v) open_[v] = f.phi[v] < 0.0f ? 1 : 0;
    for (int k = 0; k < f.nz; ++k)
      for (int j = 0; j < f.ny; ++j) rebuild_row(j, k);
  }

  /// Uncovered interior voxels in the ball (c, r), voxel units.
  std::int64_t gain(const Eigen::Vector3d& c, double r) const {
    std::int64_t g = 0;
    for_each_span(f_, c, r, [&](int j, int k, int i0, int i1) {
      const std::int32_t* p = prefix_row(j, k);
      g += p[i1 + 1] - p[i0];
    });
    return g;
  }

  void cover(const Eigen::Vector3d& c, double r) {
    for_each_span(f_, c, r, [&](int j, int k, int i0, int i1) {
      std::fill_n(open_.begin() + static_cast<std::ptrdiff_t>(f_.index(i0, j, k)), i1 - i0 + 1, 0);
      rebuild_row(j, k);
    });
  }

 private:
  const std::int32_t* prefix_row(int j, int k) const {
    return prefix_.data() + f_.row(j, k) * static_cast<std::size_t>(f_.nx + 1);
  }
  void rebuild_row(int j, int k) {
    std::int32_t* p = prefix_.data() + f_.row(j, k) * static_cast<std::size_t>(f_.nx + 1);
    const std::uint8_t* o = open_.data() + f_.index(0, j, k);
    p[0] = 0;
    for (int i = 0; i < f_.nx; ++i) p[i + 1] = p[i] + o[i];
  }

  const DenseField& f_;
  std::vector<std::uint8_t> open_;
  std::vector<std::int32_t> prefix_;
};

struct Candidate {
  int i, j, k;
  double radius;  ///< voxel units
};

/// Medial voxels (point 2 above) whose ball is at least min_radius; in grid order.
std::vector<Candidate> medial_candidates(const DenseField& f, double scale, double min_r_vox) {
  std::vector<Candidate> out;
  const double inv2h = 0.5 / f.h;
  for (int k = 1; k < f.nz - 1; ++k)
    for (int j = 1; j < f.ny - 1; ++j)
      for (int i = 1; i < f.nx - 1; ++i) {
        const float phi = f.phi[f.index(i, j, k)];
        if (phi >= 0.0f) continue;
        const double r = -static_cast<double>(phi) * scale / f.h;
        if (r < min_r_vox) continue;
        const double gx = (f.phi[f.index(i + 1, j, k)] - f.phi[f.index(i - 1, j, k)]) * inv2h;
        const double gy = (f.phi[f.index(i, j + 1, k)] - f.phi[f.index(i, j - 1, k)]) * inv2h;
        const double gz = (f.phi[f.index(i, j, k + 1)] - f.phi[f.index(i, j, k - 1)]) * inv2h;
        if (gx * gx + gy * gy + gz * gz < kMedialGradient * kMedialGradient) out.push_back({i, j, k, r});
      }
  return out;
}

}  // namespace

FillResult fill_spheres(const TriMesh& mesh, const FillOptions& opt) {
  check_mesh(mesh);
  if (opt.max_spheres < 1) throw StageError("fill", "max_spheres must be at least 1");
  if (opt.overshoot < 0.0 || !std::isfinite(opt.overshoot))
    throw StageError("fill", "overshoot must be a finite fraction >= 0");
  const double h = opt.voxel_size > 0.0 ? opt.voxel_size : default_voxel_size(mesh);
  const double min_r = opt.min_radius > 0.0 ? opt.min_radius : kDefaultMinRadiusVoxels * h;
  const double scale = 1.0 + opt.overshoot;

  // An inscribed ball of radius d fits in the bounding box, so d <= min extent / 2 and a ball grown by
  // the overshoot reaches at most overshoot * min extent / 2 beyond it: the pad keeps every ball on the
  // grid, which the outside volume needs.
  const double min_ext = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).minCoeff();
  const DenseField f = dense_field(mesh, h, opt.overshoot * 0.5 * min_ext + 2.0 * h, true);
  if (f.interior == 0) throw StageError("fill", "the mesh encloses no voxel: is it closed?");

  const std::vector<Candidate> cand = medial_candidates(f, scale, min_r / h);
  Coverage cov(f);
  const auto centre = [](const Candidate& c) { return Eigen::Vector3d(c.i, c.j, c.k); };

  // Lazy greedy (Minoux 1978): entries hold a gain computed after `stamp` balls were placed; a fresh
  // entry on top of the heap beats every stale bound below it and is the true best.
  struct Entry {
    std::int64_t gain;
    int cand;
    int stamp;
  };
  const auto worse = [](const Entry& a, const Entry& b) {
    return a.gain != b.gain ? a.gain < b.gain : a.cand > b.cand;  // ties: first in grid order wins
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(worse)> heap(worse);
  {
    std::vector<std::int64_t> g0(cand.size());
    const auto n = static_cast<std::ptrdiff_t>(cand.size());
#pragma omp parallel for schedule(dynamic, 64)
    for (std::ptrdiff_t c = 0; c < n; ++c)
      g0[static_cast<std::size_t>(c)] =
          cov.gain(centre(cand[static_cast<std::size_t>(c)]), cand[static_cast<std::size_t>(c)].radius);
    for (std::size_t c = 0; c < cand.size(); ++c)
      if (g0[c] > 0) heap.push({g0[c], static_cast<int>(c), 0});
  }

  FillResult result;
  int placed = 0;
  while (placed < opt.max_spheres && !heap.empty()) {
    Entry top = heap.top();
    heap.pop();
    const Candidate& c = cand[static_cast<std::size_t>(top.cand)];
    if (top.stamp != placed) {
      top.gain = cov.gain(centre(c), c.radius);
      top.stamp = placed;
      if (top.gain > 0) heap.push(top);  // a zero gain stays zero: drop it
      continue;
    }
    cov.cover(centre(c), c.radius);
    result.spheres.push_back({f.origin + f.h * centre(c), c.radius * f.h});
    ++placed;
  }
  if (result.spheres.empty())
    throw StageError("fill", "no sphere of radius >= " + std::to_string(min_r) +
                                 " m fits inside the mesh; lower --min-radius or the voxel size");
  result.quality = quality_on_field(mesh, f, result.spheres);
  return result;
}

FillQuality fill_quality(const TriMesh& mesh, const std::vector<TemplateSphere>& spheres, double voxel_size) {
  check_mesh(mesh);
  const double h = voxel_size > 0.0 ? voxel_size : default_voxel_size(mesh);
  // Grow the grid until every sphere is on it: volume outside the mesh is part of the measure.
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.V.colwise().maxCoeff().transpose();
  double pad = 0.0;
  for (const auto& s : spheres) {
    pad = std::max(pad, ((s.center.array() + s.radius) - hi.array()).maxCoeff());
    pad = std::max(pad, (lo.array() - (s.center.array() - s.radius)).maxCoeff());
  }
  const DenseField f = dense_field(mesh, h, pad + 2.0 * h, false);
  return quality_on_field(mesh, f, spheres);
}

}  // namespace plantdem::builder
