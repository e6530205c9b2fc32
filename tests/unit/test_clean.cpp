// Mesh cleaning: an analytic sphere/ellipsoid damaged in known ways comes back closed, manifold,
// outward and free of self-intersections, with its volume and shape kept and every repair counted;
// real scans (../shared/data) clean or reconstruct to the same guarantees; the checks themselves
// (is_closed, is_manifold, count_self_intersections, hausdorff_distance) tell good from bad meshes.
#include "builder/clean.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <vector>

#include "builder/scan_io.hpp"
#include "solver/error.hpp"

namespace fs = std::filesystem;
using namespace plantdem::builder;

namespace {

/// Icosahedron subdivided `level` times and projected onto the unit sphere: 20 * 4^level outward faces.
TriMesh icosphere(int level) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.insert(g.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
    }
    f.swap(g);
  }
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  return m;
}

/// Latitude-longitude sphere of radius r with `n` rings and `2n` segments: 4n(n-1) faces.
TriMesh uv_sphere(int n, double r) {
  TriMesh m;
  const int seg = 2 * n;
  m.V.resize((n - 1) * seg + 2, 3);
  m.V.row(0) << 0, 0, r;
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < seg; ++j) {
      const double th = std::numbers::pi * i / n, ph = 2 * std::numbers::pi * j / seg;
      m.V.row(1 + (i - 1) * seg + j) << r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th);
    }
  const int south = (n - 1) * seg + 1;
  m.V.row(south) << 0, 0, -r;
  std::vector<Eigen::Vector3i> f;
  auto id = [&](int i, int j) { return 1 + (i - 1) * seg + (j % seg); };
  for (int j = 0; j < seg; ++j) f.emplace_back(0, id(1, j), id(1, j + 1));
  for (int i = 1; i < n - 1; ++i)
    for (int j = 0; j < seg; ++j) {
      f.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      f.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  for (int j = 0; j < seg; ++j) f.emplace_back(south, id(n - 1, j + 1), id(n - 1, j));
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  return m;
}

/// Signed volume by the divergence theorem (sum of det[a b c] / 6); positive when faces point outward.
double volume(const TriMesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

/// Per-face copies of the vertices, as an STL stores them.
TriMesh explode(const TriMesh& m) {
  TriMesh s;
  s.V.resize(3 * m.F.rows(), 3);
  s.F.resize(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      s.V.row(3 * f + k) = m.V.row(m.F(f, k));
      s.F(f, k) = static_cast<int>(3 * f + k);
    }
  return s;
}

Eigen::Vector3d centroid_dir(const TriMesh& m, Eigen::Index f) {
  return ((m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0).transpose().normalized();
}

/// What the damage did, for exact checks of the repair counts.
struct Damage {
  long flipped = 0, duplicated = 0, hole_faces = 0;
};

/// Damages a unit-sphere-topology mesh whose vertices are given on the unit sphere (`unit`) and in
/// place (`m`): two holes (caps at the poles), faces duplicated near -y, faces flipped near +y, a spike
/// at +x, a fin on an edge at -x, a small detached tetrahedron; then explodes it like an STL.
TriMesh damage(const TriMesh& m, const TriMesh& unit, double R, Damage& d) {
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  std::vector<Eigen::Vector3i> f;
  std::vector<Eigen::Vector3d> V(static_cast<std::size_t>(m.V.rows()));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) V[static_cast<std::size_t>(i)] = m.V.row(i).transpose();
  // Spike: the vertex closest to +x is pulled out by 0.4 R (a nail).
  Eigen::Index spike = 0;
  for (Eigen::Index i = 0; i < unit.V.rows(); ++i)
    if (unit.V.row(i).dot(ex) > unit.V.row(spike).dot(ex)) spike = i;
  V[static_cast<std::size_t>(spike)] *= 1.4;
  Eigen::Index fin_face = -1;
  for (Eigen::Index i = 0; i < m.F.rows(); ++i) {
    const Eigen::Vector3d c = centroid_dir(unit, i);
    if (std::abs(c.dot(ez)) > std::cos(12.0 * std::numbers::pi / 180)) {  // polar caps: holes
      ++d.hole_faces;
      continue;
    }
    Eigen::Vector3i tri = m.F.row(i).transpose();
    if (c.dot(ey) > std::cos(20.0 * std::numbers::pi / 180)) {  // flipped
      std::swap(tri[1], tri[2]);
      ++d.flipped;
    }
    f.push_back(tri);
    if (c.dot(-ey) > std::cos(15.0 * std::numbers::pi / 180)) {  // duplicated, same winding
      f.push_back(tri);
      ++d.duplicated;
    }
    if (fin_face < 0 && c.dot(-ex) > std::cos(5.0 * std::numbers::pi / 180)) fin_face = i;
  }
  // Fin: a triangle standing on the first edge of a face at -x, apex 0.1 R outside.
  {
    const int a = m.F(fin_face, 0), b = m.F(fin_face, 1);
    const Eigen::Vector3d apex = (V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)]) / 2.0 * 1.1;
    V.push_back(apex);
    f.emplace_back(a, b, static_cast<int>(V.size()) - 1);
  }
  // Island: a tetrahedron 2 R away, edge 0.05 R (debris, 4 faces against thousands).
  {
    const int base = static_cast<int>(V.size());
    const double s = 0.05 * R;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(s, 0, 0), Eigen::Vector3d(0, s, 0), Eigen::Vector3d(0, 0, s)})
      V.push_back(p + Eigen::Vector3d(2 * R, 2 * R, 0));
    f.insert(f.end(), {{base, base + 2, base + 1}, {base, base + 1, base + 3}, {base, base + 3, base + 2}, {base + 1, base + 2, base + 3}});
  }
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  return explode(out);
}

void expect_good(const TriMesh& c, const CleanReport& rep, const char* what) {
  EXPECT_TRUE(is_closed(c)) << what;                   // watertight: no border edge
  EXPECT_TRUE(is_manifold(c)) << what;                 // every edge two faces, every vertex one fan
  EXPECT_EQ(count_self_intersections(c), 0) << what;   // DEM filling needs a valid inside
  EXPECT_GT(volume(c), 0.0) << what;                   // outward: positive divergence-theorem volume
  EXPECT_TRUE(rep.closed && rep.manifold && rep.outward) << what;
  EXPECT_EQ(rep.self_intersections, 0) << what;
}

fs::path shared(const char* rel) { return fs::path(PLANTDEM_SHARED_DATA) / rel; }

}  // namespace

// ---- the checks ---------------------------------------------------------------------------------

TEST(CleanChecks, ClosedAndManifoldTellGoodFromBad) {
  const TriMesh s = icosphere(1);
  EXPECT_TRUE(is_closed(s));
  EXPECT_TRUE(is_manifold(s));
  TriMesh open = s;
  open.F.conservativeResize(s.F.rows() - 1, 3);
  EXPECT_FALSE(is_closed(open));   // one face missing: three border edges
  EXPECT_TRUE(is_manifold(open));  // a border is still a manifold with boundary
  TriMesh fin = s;
  fin.V.conservativeResize(s.V.rows() + 1, 3);
  fin.V.row(s.V.rows()) << 2, 0, 0;
  fin.F.conservativeResize(s.F.rows() + 1, 3);
  fin.F.row(s.F.rows()) << s.F(0, 0), s.F(0, 1), static_cast<int>(s.V.rows());
  EXPECT_FALSE(is_manifold(fin));  // an edge with three faces
  // Bow-tie: two tetrahedra sharing one vertex (each closed; the shared vertex has two fans).
  TriMesh bow;
  bow.V.resize(7, 3);
  bow.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
  bow.F.resize(8, 3);
  bow.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6;
  EXPECT_TRUE(is_closed(bow));
  EXPECT_FALSE(is_manifold(bow));  // non-manifold vertex
}

TEST(CleanChecks, SelfIntersectionsCounted) {
  TriMesh s = icosphere(2);
  EXPECT_EQ(count_self_intersections(s), 0);  // a convex polyhedron cannot cross itself
  // Two unit spheres 1 apart in one mesh: their surfaces cross along a circle.
  TriMesh two;
  two.V.resize(2 * s.V.rows(), 3);
  two.V << s.V, (s.V.rowwise() + Eigen::RowVector3d(1, 0, 0));
  two.F.resize(2 * s.F.rows(), 3);
  two.F << s.F, (s.F.array() + static_cast<int>(s.V.rows())).matrix();
  EXPECT_GT(count_self_intersections(two), 10);  // the crossing circle cuts dozens of face pairs
}

TEST(CleanChecks, HausdorffOfConcentricSpheres) {
  const TriMesh a = icosphere(4);
  TriMesh b = a;
  b.V *= 1.1;
  // Vertices lie on the spheres; flat faces sag by at most r (1 - cos(edge/2r)) ~ 0.1 % of r at
  // level 4, so the distance is 0.1 within 0.003.
  EXPECT_NEAR(hausdorff_distance(a, b), 0.1, 3e-3);
  TriMesh cloud;
  cloud.V = b.V;
  EXPECT_NEAR(hausdorff_distance(cloud, a), 0.1, 1e-9);  // cloud points to the surface: vertices exact
}

// ---- the pipeline on damaged analytic meshes ----------------------------------------------------

TEST(Clean, DamagedSphereIsRepaired) {
  const double R = 0.03;  // 30 mm, a corm-sized sphere
  const TriMesh unit = icosphere(4);  // 5120 faces, edge ~ 0.066 R
  TriMesh ref = unit;
  ref.V *= R;
  Damage d;
  const TriMesh raw = damage(ref, unit, R, d);
  CleanReport rep;
  const TriMesh c = clean_mesh(raw, CleanOptions{}, rep);
  expect_good(c, rep, "damaged sphere");
  EXPECT_NEAR(volume(c), volume(ref), 0.02 * volume(ref));  // the cleaned volume within 2 %
  // Faired hole patches and the remesh stay within 1 % of R of the true surface.
  EXPECT_LT(hausdorff_distance(c, ref), 0.01 * R);
  const auto& r = rep.repairs;
  EXPECT_GT(r.at("duplicate_vertices_merged"), 0);       // the exploded (STL-like) input shares nothing
  EXPECT_EQ(r.at("duplicate_faces_removed"), d.duplicated);  // exactly the copies added
  EXPECT_EQ(r.at("spikes_removed"), 1);                  // the one nail, not its neighbours
  EXPECT_EQ(r.at("islands_removed"), 1);                 // the tetrahedron
  EXPECT_EQ(r.at("non_manifold_edge_faces_removed"), 1);  // the fin only, not the sheet it stands on
  EXPECT_EQ(r.at("faces_reoriented"), d.flipped);         // every flipped face, and no other
  EXPECT_EQ(r.at("holes_filled"), 3);  // two polar caps and the spike's hole
  EXPECT_EQ(r.at("remesh_iterations"), 3);
}

TEST(Clean, DamagedEllipsoidKeepsVolume) {
  // Mother-corm dimensions (paper 2.1.1, mean of 60 mother corms: 64.26 x 64.46 x 83.01 mm).
  const Eigen::Vector3d half(0.03213, 0.03223, 0.041505);
  const TriMesh unit = icosphere(4);
  TriMesh ref = unit;
  ref.V = ref.V * half.asDiagonal();
  Damage d;
  const TriMesh raw = damage(ref, unit, half.minCoeff(), d);
  CleanReport rep;
  const TriMesh c = clean_mesh(raw, CleanOptions{}, rep);
  expect_good(c, rep, "damaged ellipsoid");
  EXPECT_NEAR(volume(c), volume(ref), 0.02 * volume(ref));        // the cleaned volume within 2 %
  EXPECT_LT(hausdorff_distance(c, ref), 0.01 * half.maxCoeff());  // shape kept to 1 % of the size
  const Eigen::Vector3d ext = (c.V.colwise().maxCoeff() - c.V.colwise().minCoeff()).transpose();
  EXPECT_NEAR(ext.z(), 2 * half.z(), 1e-3);  // height within 1 mm, the dimension tolerance
}

TEST(Clean, TargetEdgeSetsResolution) {
  const TriMesh s = [] {
    TriMesh m = icosphere(3);
    m.V *= 0.03;
    return m;
  }();
  CleanOptions o;
  o.target_edge = 0.004;  // 4 mm edges on a 30 mm sphere
  CleanReport rep;
  const TriMesh c = clean_mesh(s, o, rep);
  double sum = 0;
  for (Eigen::Index f = 0; f < c.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (c.V.row(c.F(f, k)) - c.V.row(c.F(f, (k + 1) % 3))).norm();
  const double mean = sum / (3.0 * static_cast<double>(c.F.rows()));
  // isotropic_remeshing keeps edges within [4/5, 4/3] of the target; the mean lands near it.
  EXPECT_NEAR(mean, 0.004, 0.001);
  expect_good(c, rep, "remeshed sphere");
}

TEST(Clean, PointCloudIsRefused) {
  TriMesh cloud;
  cloud.V = icosphere(2).V;
  CleanReport rep;
  EXPECT_THROW(clean_mesh(cloud, CleanOptions{}, rep), plantdem::StageError);  // reconstruct first
}

// Surfaces that bound no volume (synthetic, made here): a scan cut down to a few facets, or a lone
// triangle beside a closed shell, are refused with a StageError before the mesh is oriented; orienting
// them had crashed.
TEST(Clean, TooFewFacesAreRefused) {
  TriMesh two;  // two separate facets, as an ascii STL cut after its second facet
  two.V.resize(6, 3);
  two.V << 0, 0, 0, 0.01, 0, 0, 0, 0.01, 0, 0.02, 0, 0.005, 0.03, 0, 0.005, 0.02, 0.01, 0.01;
  two.F.resize(2, 3);
  two.F << 0, 1, 2, 3, 4, 5;
  CleanReport rep;
  try {
    (void)clean_mesh(two, CleanOptions{}, rep);
    ADD_FAILURE() << "two facets were cleaned";
  } catch (const plantdem::StageError& e) {
    EXPECT_NE(std::string(e.what()).find("2 faces"), std::string::npos) << e.what();
  }
}

TEST(Clean, ShellThatBoundsNoVolumeIsRefusedBeforeOrienting) {
  TriMesh m = icosphere(1);  // 80 faces on the unit sphere, scaled to 20 mm
  m.V *= 0.020;
  const Eigen::Index nv = m.V.rows(), nf = m.F.rows();
  m.V.conservativeResize(nv + 3, 3);
  m.V.row(nv) << 0.05, 0, 0;
  m.V.row(nv + 1) << 0.06, 0, 0;
  m.V.row(nv + 2) << 0.05, 0.01, 0;
  m.F.conservativeResize(nf + 1, 3);
  m.F.row(nf) << static_cast<int>(nv), static_cast<int>(nv) + 1, static_cast<int>(nv) + 2;
  CleanOptions opt;
  opt.island_fraction = 0.0;  // keep the lone triangle: hole filling closes it into a flat shell
  CleanReport rep;
  try {
    (void)clean_mesh(m, opt, rep);
    ADD_FAILURE() << "a flat shell was oriented";
  } catch (const plantdem::StageError& e) {
    EXPECT_EQ(e.stage(), "orient") << e.what();
    EXPECT_NE(std::string(e.what()).find("bounds no volume"), std::string::npos) << e.what();
  }
}

TEST(Clean, LargeScanIsCleaned) {
  // 4 n (n - 1) = 204,480 faces at n = 226, exploded like an STL (613k vertices to merge). Its speed is
  // measured by bench/bench_mesh_to_model, not here.
  const double R = 0.03;
  const TriMesh ref = uv_sphere(226, R);
  ASSERT_EQ(ref.F.rows(), 4 * 226 * 225);
  const TriMesh raw = explode(ref);
  CleanReport rep;
  const TriMesh c = clean_mesh(raw, CleanOptions{}, rep);
  // Every copy made by exploding is merged (more if the UV grid itself repeats seam or pole vertices).
  EXPECT_GE(rep.repairs.at("duplicate_vertices_merged"), raw.V.rows() - ref.V.rows());
  expect_good(c, rep, "200k sphere");
  EXPECT_NEAR(volume(c), 4.0 / 3.0 * std::numbers::pi * R * R * R, 0.01 * volume(ref));  // sphere volume to 1 %
}

// ---- point clouds -------------------------------------------------------------------------------

TEST(Reconstruct, SampledSphereBecomesClosedSurface) {
  // 6000 points on a 30 mm sphere (Fibonacci lattice: even spacing ~1.4 mm).
  const double R = 0.03;
  const int n = 6000;
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, rho = std::sqrt(1 - z * z);
    const double ph = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    P.row(i) << R * rho * std::cos(ph), R * rho * std::sin(ph), R * z;
  }
  CleanReport rep;
  const TriMesh s = reconstruct_surface(P, Eigen::MatrixX3d(), rep);
  expect_good(s, rep, "wrapped sphere");
  TriMesh cloud;
  cloud.V = P;
  // The wrap lies `offset` outside the points and cuts chords between them: within 1 mm of each point.
  EXPECT_LT(hausdorff_distance(cloud, s), 1e-3);
  const double v = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  EXPECT_NEAR(volume(s), v, 0.03 * v);  // 3 %: the wrap's outward offset plus chord sag
}

// ---- real scans ---------------------------------------------------------------------------------

TEST(CleanReal, PeachKeepsItsVolume) {
  const fs::path p = shared("scans/015_peach_google16k_nontextured.stl");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan scan = import_scan(p, LengthUnit::m, true);
  CleanReport rep;
  const TriMesh c = clean_mesh(scan.mesh, CleanOptions{}, rep);
  expect_good(c, rep, "peach");
  EXPECT_NEAR(volume(c) * 1e6, 117.2, 0.02 * 117.2);    // PROVENANCE.md: 117.2 cm^3, within 2 %
  EXPECT_LT(hausdorff_distance(c, scan.mesh), 0.5e-3);  // a closed scan moves < 0.5 mm
}

TEST(CleanReal, DecimatedBunnyIsRepaired) {
  const fs::path p = shared("scans/bun_zipper_res4.ply");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan scan = import_scan(p, LengthUnit::m, true);
  EXPECT_FALSE(is_manifold(scan.mesh));  // PROVENANCE.md: 70 non-manifold edges
  EXPECT_FALSE(is_closed(scan.mesh));    // and 4 holes
  CleanReport rep;
  const TriMesh c = clean_mesh(scan.mesh, CleanOptions{}, rep);
  expect_good(c, rep, "bunny res4");
  EXPECT_GT(rep.repairs.at("non_manifold_repaired"), 0);
  EXPECT_GT(rep.repairs.at("duplicate_faces_removed"), 0);  // the decimation left stacked faces
  EXPECT_GE(rep.repairs.at("holes_filled"), 4);              // at least the 4 holes of the file
  // Nothing invented: every cleaned vertex lies within one coarse edge (~1 cm) of the scan; the
  // faired patches over the base holes are what comes closest to that.
  EXPECT_LT(point_distances(c.V, scan.mesh).maxCoeff(), 0.01);
  // Most of the scan kept: 90 % of its vertices within 3 mm of the cleaned surface. The thin ears of
  // this 948-face decimation cross themselves and hang on non-manifold vertices; cutting the
  // crossings and dropping the pinched-off tip moves the ear tips by up to ~4 cm.
  Eigen::VectorXd d = point_distances(scan.mesh.V, c);
  std::sort(d.begin(), d.end());
  EXPECT_LT(d(static_cast<Eigen::Index>(0.9 * static_cast<double>(d.size()))), 3e-3);
}

TEST(CleanReal, RangeScanIsReconstructed) {
  const fs::path p = shared("scans/bun000.ply");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan scan = import_scan(p, LengthUnit::m, true);
  ASSERT_TRUE(scan.mesh.is_point_cloud());
  CleanReport rep;
  const TriMesh s = reconstruct_surface(scan.mesh.V, scan.normals, rep);
  expect_good(s, rep, "bun000");
  // One view: the wrap is a thin closed shell around the sheet of points (the ears, separate pieces
  // in this view, included). All but a few stray points (whose tiny shells are dropped as islands)
  // lie within 1 mm of it, and even those within 1 cm.
  const Eigen::VectorXd d = point_distances(scan.mesh.V, s);
  const double within = static_cast<double>((d.array() < 1e-3).count()) / static_cast<double>(d.size());
  EXPECT_GT(within, 0.999);
  EXPECT_LT(d.maxCoeff(), 0.01);
}
