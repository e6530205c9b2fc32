// Triangle mesh geometries: the point-triangle closest point (solver/contact/triangle.hpp) against
// hand-computed values in every Voronoi region; the mesh gap (solver/mesh_geometry.cpp) against the box
// primitive, a brute-force scan and the planes of a convex polyhedron; the STL reader
// (solver/io/stl_reader.cpp) and the scenario's mesh keys, with every bad input an InputError naming
// the file. All meshes and STL files here are synthetic (written by the test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "solver/contact/triangle.hpp"
#include "solver/error.hpp"
#include "solver/geometry.hpp"
#include "solver/io/stl_reader.hpp"
#include "solver/mesh_geometry.hpp"
#include "solver/scenario/scenario.hpp"

using namespace plantdem;
using dem::TriangleMesh;
using dem::TriangleRegion;
using dem::Vec3;

namespace {

// Exact for these inputs up to a few ulps: every hand value below is a short binary fraction or 1/3.
constexpr double kTight = 1e-15;

void expect_vec(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

/// The 20 x 20 x 2 mm box centred on the origin as 12 outward triangles (metres).
struct Soup {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
};
Soup box_soup(const Vec3& h) {
  Soup s;
  for (int k = 0; k < 8; ++k)
    s.v.push_back(Vec3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z()));
  s.t = {{1, 3, 2}, {1, 2, 0}, {4, 6, 7}, {4, 7, 5}, {4, 5, 1}, {4, 1, 0},
         {2, 3, 7}, {2, 7, 6}, {2, 6, 4}, {2, 4, 0}, {1, 5, 7}, {1, 7, 3}};
  return s;
}

/// A flat square [-a, a]^2 at z = 0 cut into n x n cells, each split along its diagonal.
Soup floor_soup(int n, double a) {
  Soup s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.v.push_back(Vec3(-a + 2.0 * a * i / n, -a + 2.0 * a * j / n, 0.0));
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

/// A convex polyhedron inscribed in the unit sphere: latitude rings with fans at the poles.
Soup sphere_soup(int rings, int segments) {
  Soup s;
  s.v.push_back(Vec3(0, 0, 1));
  for (int r = 1; r < rings; ++r) {
    const double th = M_PI * r / rings;
    for (int k = 0; k < segments; ++k) {
      const double ph = 2.0 * M_PI * k / segments;
      s.v.push_back(Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  s.v.push_back(Vec3(0, 0, -1));
  const int south = static_cast<int>(s.v.size()) - 1;
  auto ring = [&](int r, int k) { return 1 + (r - 1) * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) s.t.push_back({0, ring(1, k), ring(1, k + 1)});
  for (int r = 1; r < rings - 1; ++r)
    for (int k = 0; k < segments; ++k) {
      s.t.push_back({ring(r, k), ring(r + 1, k), ring(r + 1, k + 1)});
      s.t.push_back({ring(r, k), ring(r + 1, k + 1), ring(r, k + 1)});
    }
  for (int k = 0; k < segments; ++k) s.t.push_back({south, ring(rings - 1, k + 1), ring(rings - 1, k)});
  return s;
}

TriangleMesh build(const Soup& s) {
  return TriangleMesh::build(s.v, s.t, "test mesh", [](int t) { return "triangle " + std::to_string(t); });
}

/// Deterministic points in [-l, l]^3 (splitmix64).
struct Points {
  unsigned long long s = 12345;
  double u() {
    s += 0x9E3779B97F4A7C15ull;
    unsigned long long z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  Vec3 next(const Vec3& l) { return Vec3((2 * u() - 1) * l.x(), (2 * u() - 1) * l.y(), (2 * u() - 1) * l.z()); }
};

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() / "plantdem_test_mesh_geometry";
  std::filesystem::create_directories(d);
  return d;
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string ascii_stl(const Soup& s, const std::string& name = "synthetic") {
  std::string out = "solid " + name + "\n";
  for (const auto& t : s.t) {
    out += "  facet normal 0 0 0\n    outer loop\n";
    for (int k : t) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", s.v[k].x(), s.v[k].y(), s.v[k].z());
      out += buf;
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid " + name + "\n";
}

std::string binary_stl(const Soup& s) {
  std::string out(80, ' ');
  out.replace(0, 5, "solid");  // some exporters start the binary header with "solid"
  const std::uint32_t n = static_cast<std::uint32_t>(s.t.size());
  out.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : s.t) {
    float rec[12] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) rec[3 + 3 * c + i] = static_cast<float>(s.v[t[c]][i]);
    out.append(reinterpret_cast<const char*>(rec), sizeof rec);
    out.append(2, '\0');
  }
  return out;
}

template <class F>
InputError input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

}  // namespace

// ---- closest point on one triangle (Ericson 5.1.5), hand-computed ----

TEST(ClosestPointOnTriangle, EveryRegionOfTheUnitRightTriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Vec3 p, q;
    TriangleRegion region;
  };
  const Case cases[] = {
      {{0.25, 0.25, 2.0}, {0.25, 0.25, 0.0}, TriangleRegion::face},      // straight above the face
      {{0.25, 0.25, -3.0}, {0.25, 0.25, 0.0}, TriangleRegion::face},     // below: the same point
      {{0.5, -1.0, 1.0}, {0.5, 0.0, 0.0}, TriangleRegion::edge_ab},      // beyond y = 0
      {{1.0, 1.0, 0.5}, {0.5, 0.5, 0.0}, TriangleRegion::edge_bc},       // beyond x + y = 1
      {{-1.0, 0.5, 0.0}, {0.0, 0.5, 0.0}, TriangleRegion::edge_ca},      // beyond x = 0
      {{-1.0, -1.0, 3.0}, {0.0, 0.0, 0.0}, TriangleRegion::vertex_a},
      {{2.0, -0.5, 0.0}, {1.0, 0.0, 0.0}, TriangleRegion::vertex_b},     // beyond b along ab and bc
      {{-0.2, 3.0, 0.0}, {0.0, 1.0, 0.0}, TriangleRegion::vertex_c},
  };
  for (const Case& k : cases) {
    const dem::TriangleClosest r = dem::closest_point_on_triangle(k.p, a, b, c);
    expect_vec(r.point, k.q, kTight);
    EXPECT_EQ(static_cast<int>(r.region), static_cast<int>(k.region)) << k.p.transpose();
  }
}

TEST(ClosestPointOnTriangle, TiltedFaceAndEdgeHandValues) {
  // Triangle on the plane x + y + z = 1: from (1, 1, 1) the foot is the centroid, distance 2/sqrt(3).
  const Vec3 a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
  const dem::TriangleClosest f = dem::closest_point_on_triangle(Vec3(1, 1, 1), a, b, c);
  expect_vec(f.point, Vec3::Constant(1.0 / 3.0), kTight);
  EXPECT_NEAR((Vec3(1, 1, 1) - f.point).norm(), 2.0 / std::sqrt(3.0), kTight);
  EXPECT_EQ(static_cast<int>(f.region), static_cast<int>(TriangleRegion::face));
  // From (1, 1, -1): beyond edge ab; the foot on ab is (1/2, 1/2, 0) (symmetric in x and y).
  const dem::TriangleClosest e = dem::closest_point_on_triangle(Vec3(1, 1, -1), a, b, c);
  expect_vec(e.point, Vec3(0.5, 0.5, 0.0), kTight);
  EXPECT_EQ(static_cast<int>(e.region), static_cast<int>(TriangleRegion::edge_ab));
  // A point on the face is its own closest point.
  const Vec3 on = 0.2 * a + 0.3 * b + 0.5 * c;
  expect_vec(dem::closest_point_on_triangle(on, a, b, c).point, on, kTight);
}

TEST(ClosestPointOnTriangle, DegeneracyTestIsScaleFree) {
  EXPECT_TRUE(dem::triangle_degenerate(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)));      // collinear
  EXPECT_TRUE(dem::triangle_degenerate(Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 1, 0)));      // repeated corner
  EXPECT_FALSE(dem::triangle_degenerate(Vec3(0, 0, 0), Vec3(1e-6, 0, 0), Vec3(0, 1e-6, 0)));  // micrometre, fine
  EXPECT_FALSE(dem::triangle_degenerate(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1e-4, 0)));   // a sliver, kept
}

// ---- mesh gap ----

TEST(MeshGap, ClosedBoxMeshEqualsTheBoxPrimitiveEverywhere) {
  // Outside, the closest point of the box surface is the same whether found by clamping or over 12
  // triangles; inside, both push out through the nearest face. Tolerance: 1e-12 of the box size
  // (round-off of the closest-point arithmetic).
  const Vec3 h(0.01, 0.01, 0.001);
  const TriangleMesh mesh = build(box_soup(h));
  EXPECT_TRUE(mesh.closed());
  dem::Geometry box, msh;
  box.def.kind = dem::GeometryKind::box;
  box.def.half_extents = h;
  msh.def.kind = dem::GeometryKind::mesh;
  msh.def.mesh = std::make_shared<const TriangleMesh>(mesh);
  box.position = msh.position = Vec3(0.3, -0.2, 0.1);  // both translated: the mesh moves with position
  Points pts;
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 x = box.position + pts.next(Vec3(0.02, 0.02, 0.004));
    const dem::WallGap gb = dem::wall_gap(box, x), gm = dem::wall_gap(msh, x);
    // Skip centre points equidistant from two faces, where the push-out face is a tie.
    if (gb.distance < 0.0) {
      const Vec3 y = x - box.position;
      const Vec3 depth = h - y.cwiseAbs();
      Vec3 s = depth;
      std::sort(s.data(), s.data() + 3);
      if (s[1] - s[0] < 1e-9) continue;
      ++inside;
    }
    ASSERT_NEAR(gm.distance, gb.distance, 1e-12 * 0.02) << x.transpose();
    expect_vec(gm.normal, gb.normal, 1e-9);
  }
  EXPECT_GT(inside, 100);
  // Points exactly above an edge and a corner: one gap, the same as the box's.
  for (const Vec3& y : {Vec3(0.0, 0.0, -0.002), Vec3(0.0, 0.0, 0.002), Vec3(0.012, 0.0, -0.002), Vec3(0.012, 0.012, 0.003),
                        Vec3(-0.0105, 0.0105, -0.0011)}) {
    const Vec3 x = box.position + y;
    EXPECT_NEAR(dem::wall_gap(msh, x).distance, dem::wall_gap(box, x).distance, 1e-15) << y.transpose();
    expect_vec(dem::wall_gap(msh, x).normal, dem::wall_gap(box, x).normal, 1e-12);
  }
}

TEST(MeshGap, InwardWoundClosedMeshIsFlippedOutwards) {
  Soup s = box_soup(Vec3(1, 2, 3));
  for (auto& t : s.t) std::swap(t[1], t[2]);
  const TriangleMesh m = build(s);
  ASSERT_TRUE(m.closed());
  EXPECT_NEAR(m.gap(Vec3(0, 0, 0)).distance, -1.0, kTight);   // centre: 1 from the x faces
  EXPECT_NEAR(m.gap(Vec3(0, 0, 5)).distance, 2.0, kTight);    // above the top face
  expect_vec(m.gap(Vec3(0, 0, 5)).normal, Vec3::UnitZ(), kTight);
  expect_vec(m.gap(Vec3(0.5, 0, 0)).normal, Vec3::UnitX(), kTight);  // inside: out through +x
}

TEST(MeshGap, TreeAgreesWithBruteForceAndConvexPlanes) {
  // The branch-and-bound tree must find the global closest point: compare with every triangle. For a
  // convex closed polyhedron the signed distance of an inside point is also max over faces of its
  // plane distance, an independent check of the sign and of the interior value.
  const TriangleMesh sphere = build(sphere_soup(16, 24));
  ASSERT_TRUE(sphere.closed());
  EXPECT_EQ(sphere.triangles().size(), 2u * 24u * 15u);
  const TriangleMesh floor = build(floor_soup(30, 0.05));  // 1800 triangles
  EXPECT_FALSE(floor.closed());
  Points pts;
  int inside = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3 y = pts.next(Vec3(1.5, 1.5, 1.5));
    const TriangleMesh::Gap t = sphere.gap(y), b = sphere.gap_brute_force(y);
    ASSERT_NEAR(t.distance, b.distance, 1e-14) << y.transpose();
    expect_vec(t.point, b.point, 1e-12);
    if (t.distance < 0.0) {
      ++inside;
      double plane = -1e300;
      for (size_t f = 0; f < sphere.triangles().size(); ++f) {
        const auto& tri = sphere.triangles()[f];
        const Vec3 &a = sphere.vertices()[tri[0]], &bb = sphere.vertices()[tri[1]], &c = sphere.vertices()[tri[2]];
        plane = std::max(plane, (y - a).dot(dem::triangle_normal(a, bb, c)));
      }
      EXPECT_NEAR(t.distance, plane, 1e-12) << y.transpose();
    }
    const Vec3 yf = pts.next(Vec3(0.07, 0.07, 0.01));
    const TriangleMesh::Gap tf = floor.gap(yf), bf = floor.gap_brute_force(yf);
    ASSERT_NEAR(tf.distance, bf.distance, 1e-15) << yf.transpose();  // cm distances: round-off ~1e-18 m
    EXPECT_GE(tf.distance, 0.0);  // an open sheet is two-sided: never inside
  }
  EXPECT_GT(inside, 500);
}

TEST(MeshGap, OpenSheetIsTwoSided) {
  const TriangleMesh floor = build(floor_soup(4, 1.0));
  const TriangleMesh::Gap above = floor.gap(Vec3(0.3, 0.1, 0.25)), below = floor.gap(Vec3(0.3, 0.1, -0.25));
  EXPECT_NEAR(above.distance, 0.25, kTight);
  EXPECT_NEAR(below.distance, 0.25, kTight);
  expect_vec(above.normal, Vec3::UnitZ(), kTight);
  expect_vec(below.normal, -Vec3::UnitZ(), kTight);
  // Over a vertex shared by six triangles: one gap, straight down, whatever triangle holds it.
  const TriangleMesh::Gap v = floor.gap(Vec3(0.5, 0.5, 0.1));
  EXPECT_NEAR(v.distance, 0.1, kTight);
  expect_vec(v.normal, Vec3::UnitZ(), kTight);
}

TEST(MeshGap, BadMeshesAreInputErrors) {
  const auto where = [](int t) { return "triangles[" + std::to_string(t) + "]"; };
  EXPECT_EQ(input_error([&] { TriangleMesh::build({}, {}, "m", where); }).where(), "m");
  EXPECT_EQ(input_error([&] { TriangleMesh::build({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}, {{0, 1, 3}}, "m", where); })
                .where(), "triangles[0]");
  const InputError e = input_error([&] {
    TriangleMesh::build({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(2, 0, 0)}, {{0, 1, 2}, {0, 1, 3}}, "m", where);
  });
  EXPECT_EQ(e.where(), "triangles[1]");
  EXPECT_NE(e.problem().find("degenerate"), std::string::npos) << e.what();
}

// ---- STL files ----

TEST(StlReader, AsciiAndBinaryGiveTheSameMesh) {
  const Soup s = box_soup(Vec3(10, 10, 1));  // mm: every coordinate exact in float and double
  const auto ascii = io::read_stl(write_file("box_ascii.stl", ascii_stl(s)));
  const auto binary = io::read_stl(write_file("box_binary.stl", binary_stl(s)));
  EXPECT_FALSE(ascii.binary);
  EXPECT_TRUE(binary.binary);
  ASSERT_EQ(ascii.corners.size(), 12u);
  ASSERT_EQ(binary.corners.size(), 12u);
  for (size_t k = 0; k < 12; ++k)
    for (int c = 0; c < 3; ++c) expect_vec(ascii.corners[k][c], binary.corners[k][c], 0.0);
  EXPECT_EQ(ascii.line[1], 9);  // second facet starts on line 9 (7 lines per facet after "solid")
}

TEST(StlReader, BadFilesNameTheFileAndLine) {
  const Soup s = box_soup(Vec3(10, 10, 1));
  std::string text = ascii_stl(s);
  // Corrupt the second vertex of the third facet (line 1 + 2 * 7 + 4 = 19).
  std::vector<std::string> lines;
  for (size_t p = 0, q; (q = text.find('\n', p)) != std::string::npos; p = q + 1) lines.push_back(text.substr(p, q - p));
  lines[18] = "      vertex 1.0 nan 2.0";
  std::string bad;
  for (const auto& l : lines) bad += l + "\n";
  auto p = write_file("bad_vertex.stl", bad);
  InputError e = input_error([&] { io::read_stl(p); });
  EXPECT_EQ(e.where(), p.string() + ":19") << e.what();

  lines[18] = "      vertex 1.0 2.0";
  bad.clear();
  for (const auto& l : lines) bad += l + "\n";
  p = write_file("short_vertex.stl", bad);
  EXPECT_EQ(input_error([&] { io::read_stl(p); }).where(), p.string() + ":19");

  p = write_file("no_endsolid.stl", text.substr(0, text.rfind("endsolid")));
  e = input_error([&] { io::read_stl(p); });
  EXPECT_EQ(e.where().rfind(p.string(), 0), 0u) << e.what();
  EXPECT_NE(e.problem().find("truncated"), std::string::npos);

  p = write_file("empty_solid.stl", "solid nothing\nendsolid nothing\n");
  e = input_error([&] { io::read_stl(p); });
  EXPECT_EQ(e.where(), p.string());
  EXPECT_NE(e.problem().find("no facets"), std::string::npos);

  const std::string bin = binary_stl(s);
  p = write_file("truncated.stl", bin.substr(0, bin.size() - 20));
  e = input_error([&] { io::read_stl(p); });
  EXPECT_EQ(e.where(), p.string());
  EXPECT_NE(e.problem().find("truncated"), std::string::npos) << e.what();

  p = write_file("garbage.stl", "PK\x03\x04 not a mesh");
  EXPECT_EQ(input_error([&] { io::read_stl(p); }).where(), p.string());
  EXPECT_EQ(input_error([&] { io::read_stl(temp_dir() / "missing.stl"); }).where(), (temp_dir() / "missing.stl").string());
}

// ---- scenario keys ----

namespace {
const char* kScenario = R"(
[simulation]
duration = 0.001
[[materials]]
name = "steel"
density = 7800.0
youngs_modulus = 2e9
poisson_ratio = 0.3
[[particles]]
material = "steel"
radius = 0.004
position = [0.0, 0.0, 0.01]
[[geometries]]
type = "mesh"
name = "plate"
material = "steel"
)";
}  // namespace

TEST(MeshScenario, StlInMillimetresAndInlineMetresBuildTheSameGeometry) {
  write_file("plate_mm.stl", ascii_stl(box_soup(Vec3(10, 10, 1))));
  const auto src = temp_dir() / "mesh.toml";
  const auto a = scenario::parse_scenario_text(std::string(kScenario) + "file = \"plate_mm.stl\"\nscale = 0.001\n"
                                               "position = [0.0, 0.0, 0.02]\n", src);
  const Soup m = box_soup(Vec3(0.01, 0.01, 0.001));
  std::string inl = "position = [0.0, 0.0, 0.02]\nvertices = [";
  for (const Vec3& v : m.v) inl += "[" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + "], ";
  inl += "]\ntriangles = [";
  for (const auto& t : m.t) inl += "[" + std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]) + "], ";
  inl += "]\nvelocity = [0.0, 0.0, -0.1]\n";
  const auto b = scenario::parse_scenario_text(std::string(kScenario) + inl, src);
  const dem::World wa = scenario::build_world(a), wb = scenario::build_world(b);
  const dem::Geometry &ga = wa.geometries()[0], &gb = wb.geometries()[0];
  ASSERT_EQ(ga.def.kind, dem::GeometryKind::mesh);
  ASSERT_TRUE(ga.def.mesh && gb.def.mesh);
  EXPECT_EQ(ga.def.mesh->vertices().size(), 8u);  // corners repeated per STL facet are merged
  EXPECT_TRUE(ga.def.mesh->closed());
  // The sphere centre is 6 mm under the bottom face (z = 0.019 m), mm * 0.001 vs metres: round-off.
  EXPECT_NEAR(dem::wall_gap(ga, Vec3(0, 0, 0.01)).distance, 0.009, 1e-15);
  EXPECT_NEAR(dem::wall_gap(gb, Vec3(0, 0, 0.01)).distance, 0.009, 1e-15);
  EXPECT_EQ(gb.def.velocity_profile.size(), 1u);
}

TEST(MeshScenario, MemoryCountsTheMeshOnce) {
  write_file("plate_mm.stl", ascii_stl(box_soup(Vec3(10, 10, 1))));
  const auto src = temp_dir() / "mesh.toml";
  const auto with_mesh = scenario::parse_scenario_text(
      std::string(kScenario) + "file = \"plate_mm.stl\"\nscale = 0.001\nposition = [0.0, 0.0, 0.02]\n", src);
  // The same plate as a box primitive: every engine array has the same size (the sphere is 9 mm away).
  std::string box = kScenario;
  box.replace(box.find("type = \"mesh\""), 13, "type = \"box\"");
  const auto with_box =
      scenario::parse_scenario_text(box + "center = [0.0, 0.0, 0.02]\nsize = [0.01, 0.01, 0.001]\n", src);
  const dem::World wm = scenario::build_world(with_mesh), wb = scenario::build_world(with_box);
  const TriangleMesh& mesh = *wm.geometries()[0].def.mesh;
  // At least its 12 triangles' corners (3 x 24 bytes each), and exactly the mesh's own count on top of
  // the box world's (nothing else differs).
  EXPECT_GE(mesh.memory_bytes(), 12u * 3u * sizeof(Vec3));
  EXPECT_EQ(wm.memory_bytes(), wb.memory_bytes() + mesh.memory_bytes());
}

TEST(MeshScenario, BadMeshInputNamesTheFile) {
  const auto src = temp_dir() / "bad.toml";
  // A degenerate facet (collinear corners) on line 2 of the STL.
  write_file("flat.stl", "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 2 0 0\n"
                         "  endloop\n endfacet\nendsolid s\n");
  InputError e = input_error([&] {
    scenario::build_world(scenario::parse_scenario_text(std::string(kScenario) + "file = \"flat.stl\"\n", src));
  });
  EXPECT_EQ(e.where(), (temp_dir() / "flat.stl").string() + ":2") << e.what();
  EXPECT_NE(e.problem().find("degenerate"), std::string::npos);
  // The same degenerate facet in a binary file: named by its facet number.
  Soup flat;
  flat.v = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  flat.t = {{0, 1, 2}};
  write_file("flat_binary.stl", binary_stl(flat));
  e = input_error([&] {
    scenario::build_world(scenario::parse_scenario_text(std::string(kScenario) + "file = \"flat_binary.stl\"\n", src));
  });
  EXPECT_EQ(e.where(), (temp_dir() / "flat_binary.stl").string() + ": facet 0 (of 1)") << e.what();
  write_file("broken.stl", "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 zero\n");
  e = input_error([&] {
    scenario::build_world(scenario::parse_scenario_text(std::string(kScenario) + "file = \"broken.stl\"\n", src));
  });
  EXPECT_EQ(e.where(), (temp_dir() / "broken.stl").string() + ":4") << e.what();
  // Neither or both of file and inline triangles; a bad index; a bad scale.
  EXPECT_NE(input_error([&] { scenario::parse_scenario_text(kScenario, src); }).where().find("geometries[0].file"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              scenario::parse_scenario_text(std::string(kScenario) + "file = \"a.stl\"\nvertices = [[0.0, 0.0, 0.0]]\n", src);
            }).where().find("geometries[0].file"), std::string::npos);
  e = input_error([&] {
    scenario::build_world(scenario::parse_scenario_text(
        std::string(kScenario) + "vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [[0, 1, 3]]\n", src));
  });
  EXPECT_NE(e.where().find("geometries[0].triangles[0]"), std::string::npos) << e.what();
  EXPECT_NE(input_error([&] {
              scenario::parse_scenario_text(std::string(kScenario) + "file = \"flat.stl\"\nscale = -1.0\n", src);
            }).where().find("geometries[0].scale"), std::string::npos);
}
