// The synthetic corm scan generator (SYNTHETIC DATA). Its truth must be right, or every property test
// over the sample scans measures against the wrong numbers; its artefacts must be there, or those
// tests prove nothing about cleaning. The topology checks below are written here from first
// principles (edge and component counts), independent of the builder's cleaning code they test.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/error.hpp"
#include "synthetic/synth_scan.hpp"

namespace plantdem::synthetic {
namespace {

namespace fs = std::filesystem;
using builder::TriMesh;
using Eigen::Index;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// Topology helpers.

std::pair<int, int> undirected(int a, int b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }

/// Number of faces on each undirected edge.
std::map<std::pair<int, int>, int> edge_face_counts(const TriMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++count[undirected(m.F(f, k), m.F(f, (k + 1) % 3))];
  return count;
}

int edges_with(const TriMesh& m, int faces) {
  int n = 0;
  for (const auto& [e, c] : edge_face_counts(m)) n += (c == faces);
  return n;
}

int edges_with_more_than_two(const TriMesh& m) {
  int n = 0;
  for (const auto& [e, c] : edge_face_counts(m)) n += (c > 2);
  return n;
}

/// Directed edges used by more than one face (two faces disagreeing on orientation, or a duplicate).
int repeated_directed_edges(const TriMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++count[{m.F(f, k), m.F(f, (k + 1) % 3)}];
  int n = 0;
  for (const auto& [e, c] : count) n += (c > 1);
  return n;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(Index n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  }
  void unite(int a, int b) { parent[static_cast<std::size_t>(find(a))] = find(b); }
};

/// Faces in each connected component (components joined through shared vertices), largest first.
std::vector<int> component_face_counts(const TriMesh& m) {
  UnionFind uf(m.V.rows());
  for (Index f = 0; f < m.F.rows(); ++f) {
    uf.unite(m.F(f, 0), m.F(f, 1));
    uf.unite(m.F(f, 1), m.F(f, 2));
  }
  std::map<int, int> faces;
  for (Index f = 0; f < m.F.rows(); ++f) ++faces[uf.find(m.F(f, 0))];
  std::vector<int> counts;
  for (const auto& [root, n] : faces) counts.push_back(n);
  std::sort(counts.rbegin(), counts.rend());
  return counts;
}

int face_components(const TriMesh& m) { return static_cast<int>(component_face_counts(m).size()); }

/// Closed loops formed by the boundary edges (edges with one face): one per hole of a surface.
int boundary_loops(const TriMesh& m) {
  UnionFind uf(m.V.rows());
  std::set<int> on_boundary;
  for (const auto& [e, c] : edge_face_counts(m))
    if (c == 1) {
      uf.unite(e.first, e.second);
      on_boundary.insert(e.first);
    }
  std::set<int> roots;
  for (int v : on_boundary) roots.insert(uf.find(v));
  return static_cast<int>(roots.size());
}

int duplicated_faces(const TriMesh& m) {
  std::map<std::array<int, 3>, int> count;
  for (Index f = 0; f < m.F.rows(); ++f) {
    std::array<int, 3> t{m.F(f, 0), m.F(f, 1), m.F(f, 2)};
    std::sort(t.begin(), t.end());
    ++count[t];
  }
  int n = 0;
  for (const auto& [t, c] : count) n += c - 1;
  return n;
}

Vector3d extents_of(const TriMesh& m) { return m.V.colwise().maxCoeff() - m.V.colwise().minCoeff(); }

Vector3d corner(const TriMesh& m, Index f, int k) { return m.V.row(m.F(f, k)).transpose(); }

/// Faces whose normal points towards the corm's vertical axis at mid-height: inward faces of a
/// surface that is star-shaped about that point.
int inward_faces(const TriMesh& m, double mid_height) {
  const Vector3d centre(0.0, 0.0, mid_height);
  int n = 0;
  for (Index f = 0; f < m.F.rows(); ++f) {
    const Vector3d a = corner(m, f, 0), b = corner(m, f, 1), c = corner(m, f, 2);
    n += ((b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) < 0.0);
  }
  return n;
}

/// Central second moments of volume (integral of x x^T over the solid, about its centroid), mm^5,
/// summed over the tetrahedra (origin, face): C_tet = V/20 (sum v v^T + s s^T), s the sum of corners.
Eigen::Matrix3d second_moments(const TriMesh& m) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  Vector3d first = Vector3d::Zero();
  double volume = 0.0;
  for (Index f = 0; f < m.F.rows(); ++f) {
    const Vector3d a = corner(m, f, 0), b = corner(m, f, 1), c = corner(m, f, 2);
    const double v = a.dot(b.cross(c)) / 6.0;
    const Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    C += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  const Vector3d centroid = first / volume;
  return C - volume * centroid * centroid.transpose();
}

/// Only the artefacts a test switches on.
SynthScanOptions no_artefacts() {
  SynthScanOptions o;
  o.noise_mm = 0.0;
  o.holes = o.spikes = o.islands = o.duplicate_faces = o.flipped_faces = o.non_manifold_edges = 0;
  return o;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("plantdem_test_synth_scan_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---------------------------------------------------------------------------------------------
// Truth.

TEST(SynthScan, ClosedMeshVolumeOfUnitCubeIsOne) {
  TriMesh cube;
  cube.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) cube.V.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  cube.F.resize(12, 3);
  cube.F << 0, 2, 3, 0, 3, 1,  // z = 0, normal -z
      4, 5, 7, 4, 7, 6,        // z = 1
      0, 1, 5, 0, 5, 4,        // y = 0
      2, 6, 7, 2, 7, 3,        // y = 1
      0, 4, 6, 0, 6, 2,        // x = 0
      1, 3, 7, 1, 7, 5;        // x = 1
  // Exact in floating point up to rounding of a dozen small sums.
  EXPECT_NEAR(closed_mesh_volume(cube), 1.0, 1e-12);
  cube.F.col(1).swap(cube.F.col(2));
  EXPECT_NEAR(closed_mesh_volume(cube), -1.0, 1e-12) << "inward faces give a negative volume";
}

TEST(SynthScan, PlainEllipsoidVolumeMatchesClosedForm) {
  // With every shape term off, the clean surface is an ellipsoid polyhedron whose vertices lie on the
  // ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 (an even grid puts vertices on the axes, so the extents
  // are the full axes). Being inscribed, it is slightly smaller; the deficit falls as h^2.
  SynthScanOptions o = no_artefacts();
  o.lobe_amplitude = o.top_flattening = o.taper = 0.0;
  o.dims_mm = {60.0, 40.0, 80.0};
  const double exact = 4.0 / 3.0 * std::numbers::pi * 30.0 * 20.0 * 40.0;
  o.resolution = 96;
  const SynthScan fine = make_synthetic_corm(o);
  o.resolution = 48;
  const SynthScan coarse = make_synthetic_corm(o);
  const double err_fine = (exact - fine.true_volume_mm3) / exact;
  const double err_coarse = (exact - coarse.true_volume_mm3) / exact;
  EXPECT_GT(err_fine, 0.0) << "an inscribed polyhedron is inside the ellipsoid";
  EXPECT_LT(err_fine, 0.005) << "the bound on mass properties at fine resolution (0.5 %)";
  // Second-order convergence: halving h divides the deficit by ~4; 0.35 leaves room for the grid's
  // non-uniformity.
  EXPECT_LT(err_fine, 0.35 * err_coarse);
}

TEST(SynthScan, ExtentsAreExactlyTheRequestedDims) {
  for (const char* preset : {"mother", "sister1", "sister2"}) {
    SynthScanOptions o;
    o.dims_mm = corm_preset_dims_mm(preset);
    const SynthScan scan = make_synthetic_corm(o);
    const Vector3d ext = extents_of(scan.clean);
    for (int k = 0; k < 3; ++k) {
      // One scale per axis maps the extent onto the target; only rounding remains (1e-9 mm).
      EXPECT_NEAR(ext[k], o.dims_mm[k], 1e-9) << preset << " axis " << k;
      EXPECT_NEAR(scan.true_dims_mm[k], o.dims_mm[k], 1e-9) << preset << " axis " << k;
    }
    EXPECT_GE(scan.true_dims_mm.x(), scan.true_dims_mm.y()) << "length on x, width on y";
  }
}

TEST(SynthScan, PresetsAreThePapersCormSizes) {
  // The paper lists the mother corm as 64.26 x 64.46 x 83.01 mm; the longer goes on x.
  EXPECT_EQ(corm_preset_dims_mm("mother"), Vector3d(64.46, 64.26, 83.01));
  EXPECT_EQ(corm_preset_dims_mm("sister1"), Vector3d(32.06, 29.01, 40.85));
  EXPECT_EQ(corm_preset_dims_mm("sister2"), Vector3d(27.44, 25.62, 31.74));
  EXPECT_THROW(corm_preset_dims_mm("grandmother"), InputError);
}

TEST(SynthScan, TruthIsMeasuredOnAClosedOutwardSurface) {
  const SynthScan scan = make_synthetic_corm(SynthScanOptions{});
  const TriMesh& c = scan.clean;
  EXPECT_EQ(c.F.rows(), 12 * 48 * 48) << "resolution 96: 48 x 48 cells on each cube face, two triangles each";
  EXPECT_EQ(edges_with(c, 2) * 2, c.F.rows() * 3) << "every edge has exactly two faces: closed, manifold";
  EXPECT_EQ(repeated_directed_edges(c), 0) << "neighbours traverse shared edges oppositely: oriented";
  EXPECT_EQ(face_components(c), 1);
  EXPECT_EQ(inward_faces(c, 0.5 * c.V.col(2).maxCoeff()), 0);
  EXPECT_GT(scan.true_volume_mm3, 0.0);
  EXPECT_NEAR(closed_mesh_volume(c), scan.true_volume_mm3, 1e-9 * scan.true_volume_mm3);
  // Euler characteristic of a sphere: V - E + F = 2.
  EXPECT_EQ(c.V.rows() - edges_with(c, 2) + c.F.rows(), 2);
}

TEST(SynthScan, CormIsMirrorSymmetricWithDistinctHorizontalMoments) {
  for (const char* preset : {"mother", "sister1", "sister2"}) {
    SynthScanOptions o;
    o.dims_mm = corm_preset_dims_mm(preset);
    const Eigen::Matrix3d C = second_moments(make_synthetic_corm(o).clean);
    const double scale = C.diagonal().maxCoeff();
    // Mirror symmetry about x = 0 and y = 0 makes the products of inertia vanish, so the principal
    // axes are the generator's axes and the truth dims are principal-frame extents. Rounding only.
    EXPECT_LT(std::abs(C(0, 1)), 1e-9 * scale) << preset;
    EXPECT_LT(std::abs(C(0, 2)), 1e-9 * scale) << preset;
    EXPECT_LT(std::abs(C(1, 2)), 1e-9 * scale) << preset;
    // Horizontal moments at least 3 % apart (even where length ~ width, the mother corm), so the
    // perturbation a cleaned scan brings cannot turn its horizontal principal axes far.
    EXPECT_GT((C(0, 0) - C(1, 1)) / (C(0, 0) + C(1, 1)), 0.03) << preset;
    // Height is the largest principal extent and moment, as mesh-to-model's principal frame expects.
    EXPECT_GT(C(2, 2), 1.2 * C(0, 0)) << preset;
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism.

TEST(SynthScan, SameSeedSameScanOtherSeedOtherScan) {
  SynthScanOptions o;
  o.resolution = 48;
  const SynthScan a = make_synthetic_corm(o);
  const SynthScan b = make_synthetic_corm(o);
  // Bitwise: the generator draws from mt19937_64 (fixed by the standard) through its own variates.
  EXPECT_TRUE(a.mesh.V == b.mesh.V);
  EXPECT_TRUE(a.mesh.F == b.mesh.F);
  EXPECT_EQ(a.true_volume_mm3, b.true_volume_mm3);
  o.seed = 2;
  const SynthScan c = make_synthetic_corm(o);
  EXPECT_FALSE(a.mesh.V.rows() == c.mesh.V.rows() && a.mesh.V == c.mesh.V);
  EXPECT_FALSE(a.mesh.F.rows() == c.mesh.F.rows() && a.mesh.F == c.mesh.F);
  // The truth does not depend on the seed: the artefacts do.
  EXPECT_EQ(a.true_volume_mm3, c.true_volume_mm3);
  EXPECT_TRUE(a.clean.V == c.clean.V);
}

TEST(SynthScan, FirstVariatesAreFixedAcrossPlatforms) {
  // A regression anchor: the same seed must give the same scan on every standard library. The noise
  // shift of vertex 0 at seed 1 (0.1 mm times the first Box-Muller variate), recorded from this
  // generator; a change here means the bundled sample scans no longer regenerate bit for bit.
  SynthScanOptions o = no_artefacts();
  o.noise_mm = 0.1;
  const SynthScan s = make_synthetic_corm(o);
  const double shift = (s.mesh.V.row(0) - s.clean.V.row(0)).norm();
  EXPECT_GT(shift, 0.0);
  // 1e-12 mm covers last-bit differences between libm's log and cos.
  EXPECT_NEAR(shift, 0.079853347423846463, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Artefacts, one at a time so each count is exact.

TEST(SynthScan, NoiseIsAlongTheNormalsWithTheRequestedSpread) {
  SynthScanOptions o = no_artefacts();
  o.noise_mm = 0.1;
  const SynthScan s = make_synthetic_corm(o);
  ASSERT_EQ(s.mesh.V.rows(), s.clean.V.rows()) << "no vertex removed or added";
  // Area-weighted vertex normals of the clean surface.
  Eigen::MatrixX3d n = Eigen::MatrixX3d::Zero(s.clean.V.rows(), 3);
  for (Index f = 0; f < s.clean.F.rows(); ++f) {
    const Vector3d a = corner(s.clean, f, 0), b = corner(s.clean, f, 1), c = corner(s.clean, f, 2);
    const Vector3d w = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) n.row(s.clean.F(f, k)) += w.transpose();
  }
  double sum_sq = 0.0, sum = 0.0, worst_tangential = 0.0;
  for (Index v = 0; v < s.clean.V.rows(); ++v) {
    const Vector3d d = (s.mesh.V.row(v) - s.clean.V.row(v)).transpose();
    const Vector3d nv = n.row(v).transpose().normalized();
    sum += d.dot(nv);
    sum_sq += d.squaredNorm();
    worst_tangential = std::max(worst_tangential, (d - d.dot(nv) * nv).norm());
  }
  const auto N = static_cast<double>(s.clean.V.rows());
  // ~14k samples: the RMS's relative standard error is 1/sqrt(2N) ~ 0.6 %; 3 % is five of them.
  EXPECT_NEAR(std::sqrt(sum_sq / N), 0.1, 0.003);
  // The mean's standard error is 0.1/sqrt(N) ~ 0.0009 mm; 0.004 mm is over four of them.
  EXPECT_NEAR(sum / N, 0.0, 0.004);
  EXPECT_LT(worst_tangential, 1e-9) << "noise moves vertices along the normal only";
  // Zero-mean noise of 0.1 mm barely moves the volume (a shell of area ~14,000 mm^2 x mean shift).
  EXPECT_NEAR(closed_mesh_volume(s.mesh), s.true_volume_mm3, 0.002 * s.true_volume_mm3);
}

TEST(SynthScan, HolesLeaveOneBoundaryLoopEach) {
  SynthScanOptions o = no_artefacts();
  o.holes = 3;
  const SynthScan s = make_synthetic_corm(o);
  EXPECT_EQ(s.artefacts.holes, 3);
  EXPECT_EQ(boundary_loops(s.mesh), 3);
  EXPECT_EQ(s.clean.F.rows() - s.mesh.F.rows(), s.artefacts.hole_faces_removed);
  // Each hole is a scanner shadow a few mm across: 0.045 x mean dim radius ~ 3.2 mm on the mother,
  // about 30 faces at resolution 96; bounded so no hole swallows the corm.
  EXPECT_GT(s.artefacts.hole_faces_removed, 3 * 5);
  EXPECT_LT(s.artefacts.hole_faces_removed, 3 * 200);
  EXPECT_EQ(edges_with_more_than_two(s.mesh), 0);
  // Half the radius, about a quarter of the faces per hole (area ~ radius^2; 0.4 leaves room for the
  // grid's granularity).
  o.hole_radius /= 2.0;
  const SynthScan small = make_synthetic_corm(o);
  EXPECT_EQ(boundary_loops(small.mesh), 3);
  EXPECT_LT(small.artefacts.hole_faces_removed, 0.4 * s.artefacts.hole_faces_removed);
}

TEST(SynthScan, SpikesPullSingleVerticesFarOut) {
  SynthScanOptions o = no_artefacts();
  o.spikes = 2;
  const SynthScan s = make_synthetic_corm(o);
  ASSERT_EQ(s.mesh.V.rows(), s.clean.V.rows());
  int far = 0;
  for (Index v = 0; v < s.clean.V.rows(); ++v)
    far += ((s.mesh.V.row(v) - s.clean.V.row(v)).norm() > 0.2 * o.dims_mm.maxCoeff());
  EXPECT_EQ(far, 2) << "two nails a quarter of the height long";
  EXPECT_EQ(s.artefacts.spikes, 2);
  EXPECT_GT(closed_mesh_volume(s.mesh), s.true_volume_mm3) << "outward spikes add volume";
}

TEST(SynthScan, IslandsAreSeparateSmallPiecesAwayFromTheCorm) {
  SynthScanOptions o = no_artefacts();
  o.islands = 3;
  const SynthScan s = make_synthetic_corm(o);
  const std::vector<int> pieces = component_face_counts(s.mesh);
  ASSERT_EQ(pieces.size(), 1u + 3u);
  EXPECT_EQ(pieces[0], s.clean.F.rows()) << "the corm is the largest piece, whole";
  EXPECT_EQ(s.mesh.F.rows() - s.clean.F.rows(), s.artefacts.island_faces);
  // Each piece under 1 % of the corm's faces, so a 5 % island threshold (CleanOptions) removes it.
  for (std::size_t k = 1; k < pieces.size(); ++k)
    EXPECT_LT(pieces[k], 0.01 * static_cast<double>(s.clean.F.rows())) << "island " << k;
  // Every island vertex lies outside the corm's bounding box (they cannot touch the corm).
  const Vector3d lo = s.clean.V.colwise().minCoeff(), hi = s.clean.V.colwise().maxCoeff();
  for (Index v = s.clean.V.rows(); v < s.mesh.V.rows(); ++v) {
    const Vector3d p = s.mesh.V.row(v).transpose();
    const bool inside = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    EXPECT_FALSE(inside) << "island vertex " << v << " inside the corm's box";
  }
  EXPECT_GT(extents_of(s.mesh).z(), s.true_dims_mm.z()) << "the scanner table lies below the corm";
}

TEST(SynthScan, DuplicateFacesAreExactCopies) {
  SynthScanOptions o = no_artefacts();
  o.duplicate_faces = 30;
  const SynthScan s = make_synthetic_corm(o);
  EXPECT_EQ(duplicated_faces(s.mesh), 30);
  EXPECT_EQ(s.mesh.F.rows(), s.clean.F.rows() + 30);
}

TEST(SynthScan, FlippedFacesPointInward) {
  SynthScanOptions o = no_artefacts();
  o.flipped_faces = 30;
  const SynthScan s = make_synthetic_corm(o);
  const double mid = 0.5 * s.true_dims_mm.z();
  ASSERT_EQ(inward_faces(s.clean, mid), 0) << "the clean corm is star-shaped about mid-height";
  EXPECT_EQ(inward_faces(s.mesh, mid), 30);
  EXPECT_GT(repeated_directed_edges(s.mesh), 0) << "a flipped face runs its edges the same way as its neighbours";
}

TEST(SynthScan, FinsMakeNonManifoldEdges) {
  SynthScanOptions o = no_artefacts();
  o.non_manifold_edges = 2;
  const SynthScan s = make_synthetic_corm(o);
  EXPECT_EQ(edges_with(s.mesh, 3), 2) << "each fin stands on one existing edge";
  EXPECT_EQ(s.mesh.F.rows(), s.clean.F.rows() + 2 * 2) << "two triangles per fin";
  EXPECT_EQ(face_components(s.mesh), 1) << "fins are glued on, not islands";
}

TEST(SynthScan, DefaultScanCarriesEveryArtefact) {
  const SynthScanOptions o;
  const SynthScan s = make_synthetic_corm(o);
  EXPECT_EQ(face_components(s.mesh), 1 + o.islands);
  EXPECT_GT(edges_with(s.mesh, 1), 0) << "holes, fins and the table piece have boundary edges";
  EXPECT_GE(edges_with_more_than_two(s.mesh), o.non_manifold_edges);
  EXPECT_GE(duplicated_faces(s.mesh), o.duplicate_faces);
  EXPECT_EQ(s.artefacts.holes, o.holes);
  EXPECT_EQ(s.artefacts.spikes, o.spikes);
  EXPECT_EQ(s.artefacts.flipped_faces, o.flipped_faces);
}

// ---------------------------------------------------------------------------------------------
// Options.

TEST(SynthScan, BadOptionsAreInputErrors) {
  auto fails = [](auto change) {
    SynthScanOptions o;
    change(o);
    EXPECT_THROW(make_synthetic_corm(o), InputError);
  };
  fails([](SynthScanOptions& o) { o.dims_mm = {30.0, 40.0, 50.0}; });  // length < width
  fails([](SynthScanOptions& o) { o.dims_mm = {60.0, 40.0, 50.0}; });  // height not largest
  fails([](SynthScanOptions& o) { o.dims_mm = {0.0, 0.0, 50.0}; });
  fails([](SynthScanOptions& o) { o.dims_mm = {NAN, 40.0, 50.0}; });
  fails([](SynthScanOptions& o) { o.resolution = 4; });
  fails([](SynthScanOptions& o) { o.holes = -1; });
  fails([](SynthScanOptions& o) { o.hole_radius = 0.5; });
  fails([](SynthScanOptions& o) { o.noise_mm = 5.0; });
  fails([](SynthScanOptions& o) { o.lobe_amplitude = -0.1; });
  fails([](SynthScanOptions& o) {  // more duplicates than faces
    o.resolution = 8;
    o.duplicate_faces = 5000;
  });
  try {
    SynthScanOptions o;
    o.dims_mm = {30.0, 40.0, 50.0};
    validate(o);
    FAIL() << "length < width accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--dims");
    EXPECT_FALSE(e.fix().empty());
  }
}

// ---------------------------------------------------------------------------------------------
// Writers.

TEST(SynthScan, WritesEveryFormatWithItsTruth) {
  const fs::path dir = fresh_dir("formats");
  SynthScanOptions o;
  o.dims_mm = corm_preset_dims_mm("sister2");
  o.resolution = 32;
  const SynthScan s = make_synthetic_corm(o);
  const auto nV = s.mesh.V.rows(), nF = s.mesh.F.rows();
  auto count_prefix = [](const std::string& text, const std::string& prefix) {
    std::istringstream in(text);
    long n = 0;
    for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
    return n;
  };

  write_synthetic_scan(dir / "c.stl", s, o);
  const std::string stl = slurp(dir / "c.stl");
  ASSERT_EQ(stl.size(), 84u + 50u * static_cast<std::size_t>(nF)) << "binary STL: header, count, 50 bytes a face";
  EXPECT_NE(stl.rfind("solid", 0), 0u) << "a binary header starting 'solid' reads as ascii";
  std::uint32_t count = 0;
  std::memcpy(&count, stl.data() + 80, 4);
  EXPECT_EQ(count, static_cast<std::uint32_t>(nF));
  float first[3];
  std::memcpy(first, stl.data() + 84 + 12, 12);  // first vertex of the first face, after its normal
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(first[k], s.mesh.V(s.mesh.F(0, 0), k), 1e-5) << "float32 of a coordinate < 100 mm";

  SynthScanOptions ascii = o;
  ascii.ascii_stl = true;
  write_synthetic_scan(dir / "a.stl", s, ascii);
  const std::string astl = slurp(dir / "a.stl");
  EXPECT_EQ(astl.rfind("solid", 0), 0u);
  EXPECT_EQ(count_prefix(astl, "  facet normal"), nF);

  write_synthetic_scan(dir / "c.ply", s, o);
  const std::string ply = slurp(dir / "c.ply");
  EXPECT_NE(ply.find("element vertex " + std::to_string(nV) + "\n"), std::string::npos);
  EXPECT_NE(ply.find("element face " + std::to_string(nF) + "\n"), std::string::npos);
  EXPECT_EQ(count_prefix(ply, "3 "), nF);

  write_synthetic_scan(dir / "c.obj", s, o);
  const std::string objtext = slurp(dir / "c.obj");
  EXPECT_EQ(count_prefix(objtext, "v "), nV);
  EXPECT_EQ(count_prefix(objtext, "f "), nF);
  {
    std::istringstream in(objtext.substr(objtext.find("\nv ") + 3));
    double x = 0, y = 0, z = 0;
    in >> x >> y >> z;
    EXPECT_NEAR(x, s.mesh.V(0, 0), 1e-6) << "six decimals of a mm";
    EXPECT_NEAR(z, s.mesh.V(0, 2), 1e-6);
  }

  write_synthetic_scan(dir / "c.off", s, o);
  const std::string offtext = slurp(dir / "c.off");
  EXPECT_EQ(offtext.rfind("OFF\n" + std::to_string(nV) + " " + std::to_string(nF) + " 0\n", 0), 0u);

  write_synthetic_scan(dir / "c.xyz", s, o);
  const std::string xyztext = slurp(dir / "c.xyz");
  EXPECT_EQ(std::count(xyztext.begin(), xyztext.end(), '\n'), nV);

  for (const char* name : {"c.stl", "a.stl", "c.ply", "c.obj", "c.off", "c.xyz"}) {
    const auto truth = nlohmann::json::parse(slurp(dir / (std::string(name) + ".truth.json")));
    EXPECT_EQ(truth.at("synthetic"), true) << name;
    EXPECT_EQ(truth.at("units"), "mm");
    EXPECT_EQ(truth.at("true_volume_mm3").get<double>(), s.true_volume_mm3) << "JSON doubles round-trip";
    for (int k = 0; k < 3; ++k) EXPECT_EQ(truth.at("true_dims_mm").at(k).get<double>(), s.true_dims_mm[k]);
    EXPECT_EQ(truth.at("options").at("seed").get<std::uint64_t>(), o.seed);
    EXPECT_EQ(truth.at("options").at("resolution").get<int>(), o.resolution);
    EXPECT_EQ(truth.at("artefacts").at("holes").get<int>(), s.artefacts.holes);
  }
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "c.xyz.truth.json")).at("face_count"), 0) << "a point cloud";
  // Only the scans and their sidecars: no temporary left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 12);
  fs::remove_all(dir);
}

TEST(SynthScan, UnknownFormatWritesNothing) {
  const fs::path dir = fresh_dir("unknown");
  SynthScanOptions o;
  o.resolution = 16;
  const SynthScan s = make_synthetic_corm(o);
  EXPECT_THROW(write_synthetic_scan(dir / "c.vtk", s, o), InputError);
  EXPECT_THROW(write_synthetic_scan(dir / "missing" / "c.stl", s, o), InputError) << "no such folder";
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace plantdem::synthetic
