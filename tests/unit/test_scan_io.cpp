// Scan import and mesh export: every bad-input error names the file, each format reads
// back what was written (positions and winding), and real scans load with their known sizes.
#include "builder/scan_io.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "solver/error.hpp"

namespace fs = std::filesystem;
using plantdem::InputError;
using namespace plantdem::builder;

namespace {

/// Icosahedron of circumradius r: 12 vertices, 20 outward (counter-clockwise) faces.
TriMesh icosahedron(double r) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh m;
  m.V.resize(12, 3);
  m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1,
      -t, 0, 1;
  m.V *= r / std::sqrt(1.0 + t * t);
  m.F.resize(20, 3);
  m.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4,
      2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  return m;
}

/// Signed volume by the divergence theorem, sum of det[a b c]/6: positive for outward winding.
double signed_volume(const TriMesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

/// Largest distance from any vertex of `a` to the nearest vertex of `b` (small meshes: brute force).
double vertex_set_distance(const TriMesh& a, const TriMesh& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.V.rows(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < b.V.rows(); ++j) best = std::min(best, (a.V.row(i) - b.V.row(j)).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

class ScanIo : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("plantdem_scan_io_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name) const { return dir_ / name; }
  void write_text(const fs::path& p, const std::string& text) const { std::ofstream(p, std::ios::binary) << text; }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }

  /// The import throws InputError whose `where` is the file and whose message contains `needle`.
  void expect_input_error(const fs::path& p, const std::string& needle, LengthUnit u = LengthUnit::mm, bool given = false) {
    try {
      (void)import_scan(p, u, given);
      ADD_FAILURE() << "no error for " << p;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().rfind(p.string(), 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

/// ASCII writers in the file's own unit (the mesh is written as it is, no scaling).
std::string ascii_stl(const TriMesh& m) {
  std::ostringstream os;
  os.precision(12);
  os << "solid ico\n";
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    os << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) os << "   vertex " << m.V(m.F(f, k), 0) << ' ' << m.V(m.F(f, k), 1) << ' ' << m.V(m.F(f, k), 2) << '\n';
    os << "  endloop\n endfacet\n";
  }
  os << "endsolid ico\n";
  return os.str();
}
std::string ascii_obj(const TriMesh& m) {
  std::ostringstream os;
  os.precision(12);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) os << "v " << m.V(v, 0) << ' ' << m.V(v, 1) << ' ' << m.V(v, 2) << '\n';
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) os << "f " << m.F(f, 0) + 1 << ' ' << m.F(f, 1) + 1 << ' ' << m.F(f, 2) + 1 << '\n';
  return os.str();
}
std::string ascii_ply(const TriMesh& m) {
  std::ostringstream os;
  os.precision(12);
  os << "ply\nformat ascii 1.0\nelement vertex " << m.V.rows() << "\nproperty float x\nproperty float y\nproperty float z\n"
     << "element face " << m.F.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) os << m.V(v, 0) << ' ' << m.V(v, 1) << ' ' << m.V(v, 2) << '\n';
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) os << "3 " << m.F(f, 0) << ' ' << m.F(f, 1) << ' ' << m.F(f, 2) << '\n';
  return os.str();
}
std::string ascii_off(const TriMesh& m) {
  std::ostringstream os;
  os.precision(12);
  os << "OFF\n" << m.V.rows() << ' ' << m.F.rows() << " 0\n";
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) os << m.V(v, 0) << ' ' << m.V(v, 1) << ' ' << m.V(v, 2) << '\n';
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) os << "3 " << m.F(f, 0) << ' ' << m.F(f, 1) << ' ' << m.F(f, 2) << '\n';
  return os.str();
}

/// Binary STL written byte by byte so that a test can plant a NaN (write_mesh refuses to).
void binary_stl_raw(const fs::path& p, const TriMesh& m) {
  std::ofstream os(p, std::ios::binary);
  std::array<char, 80> header{};
  os.write(header.data(), 80);
  const auto n = static_cast<std::uint32_t>(m.F.rows());
  os.write(reinterpret_cast<const char*>(&n), 4);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    std::array<float, 12> v{};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) v[static_cast<std::size_t>(3 + 3 * k + d)] = static_cast<float>(m.V(m.F(f, k), d));
    os.write(reinterpret_cast<const char*>(v.data()), 48);
    const std::uint16_t attr = 0;
    os.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

}  // namespace

// ---- bad input ----------------------------------------------------------------------------------

TEST_F(ScanIo, MissingFileNamesTheFile) {
  expect_input_error(file("nope.stl"), "does not exist");  // the user must learn which path was wrong
}

TEST_F(ScanIo, EmptyFileIsRejected) {
  write_text(file("empty.stl"), "");
  expect_input_error(file("empty.stl"), "empty");  // 0 bytes: nothing to import
}

TEST_F(ScanIo, UnknownExtensionIsRejected) {
  write_text(file("scan.fbx"), ascii_obj(icosahedron(20.0)));
  expect_input_error(file("scan.fbx"), "unknown scan format");  // only the five documented formats
}

TEST_F(ScanIo, TruncatedBinaryStlIsRejected) {
  // write_mesh writes mm from metres: a 20 mm icosahedron; then cut off the last 30 bytes.
  const fs::path p = file("cut.stl");
  write_mesh(p, icosahedron(0.020));
  ASSERT_EQ(fs::file_size(p), 84u + 50u * 20u);  // the writer's own layout: 80 + 4 + 50 per triangle
  fs::resize_file(p, 84 + 50 * 20 - 30);
  expect_input_error(p, "truncated");  // 970 of 1084 bytes must not load as a partial mesh
}

TEST_F(ScanIo, BinaryStlShorterThanItsHeaderIsRejected) {
  write_text(file("tiny.stl"), std::string(40, '\x01'));
  expect_input_error(file("tiny.stl"), "truncated");  // 40 bytes < 84-byte header
}

TEST_F(ScanIo, NanCoordinateInBinaryStlIsRejected) {
  TriMesh m = icosahedron(20.0);
  m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  binary_stl_raw(file("nan.stl"), m);
  expect_input_error(file("nan.stl"), "NaN");  // a NaN vertex poisons every later stage
}

TEST_F(ScanIo, NanCoordinateInObjIsRejected) {
  // assimp parses "nan" in ascii files without complaint; the import must still refuse it.
  write_text(file("nan.obj"), "v 0 0 0\nv 10 0 0\nv 0 10 0\nv nan 0 10\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  expect_input_error(file("nan.obj"), "NaN");
}

TEST_F(ScanIo, InfCoordinateInXyzIsRejected) {
  write_text(file("inf.xyz"), "0 0 0\n10 0 0\n0 10 0\ninf 0 10\n0 0 10\n");
  expect_input_error(file("inf.xyz"), "NaN or infinite");  // strtod reads "inf"; the check must catch it
}

TEST_F(ScanIo, FewerThanFourPointsIsRejected) {
  write_text(file("three.xyz"), "0 0 0\n10 0 0\n0 10 0\n");
  expect_input_error(file("three.xyz"), "distinct points");  // 3 points span no volume
  // One STL triangle repeats its 3 vertices; duplicates do not count.
  TriMesh tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 0, 10, 0, 0, 0, 10, 0;
  tri.F.resize(2, 3);
  tri.F << 0, 1, 2, 0, 2, 1;
  write_text(file("one.stl"), ascii_stl(tri));
  expect_input_error(file("one.stl"), "only 3 distinct points");
}

TEST_F(ScanIo, FlatPatchIsRejected) {
  // A 3 x 3 grid of points, 40 mm square, all at z = 0: a scan of one side of a board.
  TriMesh g;
  g.V.resize(9, 3);
  for (int i = 0; i < 9; ++i) g.V.row(i) << 20.0 * (i % 3), 20.0 * (i / 3), 0.0;
  g.F.resize(8, 3);
  int f = 0;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) {
      const int a = 3 * r + c;
      g.F.row(f++) << a, a + 1, a + 4;
      g.F.row(f++) << a, a + 4, a + 3;
    }
  write_text(file("flat.obj"), ascii_obj(g));
  expect_input_error(file("flat.obj"), "flat patch");  // PCA: the third singular value is 0
}

TEST_F(ScanIo, MetresWithoutUnitsIsRejectedNamingTheUnit) {
  // 0.02 m circumradius written as plain numbers: read as mm it is a 0.04 mm corm.
  write_text(file("metres.obj"), ascii_obj(icosahedron(0.020)));
  try {
    (void)import_scan(file("metres.obj"), LengthUnit::mm, false);
    FAIL() << "no error for a scan in metres read as mm";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), file("metres.obj").string());
    EXPECT_NE(e.problem().find("looks like metres"), std::string::npos) << e.what();
    EXPECT_EQ(e.fix(), "pass --units m") << e.what();  // the fix the command line can act on
  }
  // With the unit given the same file loads, scaled to metres: extent 2 r cos(...) ~ 0.0340 m
  // (icosahedron vertex coordinates reach r * t / sqrt(1 + t^2) = 0.85065 r along each axis).
  const ImportedScan s = import_scan(file("metres.obj"), LengthUnit::m, true);
  const double ext = (s.mesh.V.colwise().maxCoeff() - s.mesh.V.colwise().minCoeff()).maxCoeff();
  EXPECT_NEAR(ext, 2 * 0.020 * 0.8506508083520399, 5e-9);  // assimp keeps float32: 2^-24 relative
}

TEST_F(ScanIo, GivenUnitOutsideRangeOnlyWarns) {
  write_text(file("metres.obj"), ascii_obj(icosahedron(0.020)));
  std::string warning;
  const ImportedScan s = import_scan(file("metres.obj"), LengthUnit::mm, true, &warning);
  EXPECT_EQ(s.mesh.F.rows(), 20);                              // the user insisted: load it
  EXPECT_NE(warning.find("pass --units m"), std::string::npos);  // but say what looks wrong
}

TEST(ScanIoUnits, ParseAndScale) {
  EXPECT_EQ(parse_length_unit("cm", "--units"), LengthUnit::cm);
  EXPECT_DOUBLE_EQ(metres_per(LengthUnit::cm), 0.01);  // exact SI prefix
  try {
    (void)parse_length_unit("inch", "--units");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--units");  // the option, not a file, is what the user must fix
  }
}

// ---- round trips --------------------------------------------------------------------------------

TEST_F(ScanIo, AsciiFormatsRoundTrip) {
  const TriMesh mm = icosahedron(20.0);  // file units (mm)
  TriMesh metres = mm;
  metres.V *= 1e-3;
  const double v0 = signed_volume(metres);
  const std::array<std::pair<const char*, std::string>, 4> files{
      {{"a.stl", ascii_stl(mm)}, {"a.obj", ascii_obj(mm)}, {"a.ply", ascii_ply(mm)}, {"a.off", ascii_off(mm)}}};
  for (const auto& [name, text] : files) {
    write_text(file(name), text);
    const ImportedScan s = import_scan(file(name), LengthUnit::mm, false);
    EXPECT_EQ(s.mesh.F.rows(), 20) << name;                            // every face read
    EXPECT_LT(vertex_set_distance(s.mesh, metres), 3e-9) << name;      // float32 of 20 mm: 1.2e-9 m
    EXPECT_NEAR(signed_volume(s.mesh), v0, 1e-6 * v0) << name;         // winding kept: volume sign
    EXPECT_EQ(s.format, fs::path(name).extension().string().substr(1)) << name;
  }
}

TEST_F(ScanIo, BinaryStlAndPlyRoundTrip) {
  const TriMesh m = icosahedron(0.020);
  const double v0 = signed_volume(m);
  for (const char* name : {"b.stl", "b.ply"}) {
    write_mesh(file(name), m);  // mm on disk
    const ImportedScan s = import_scan(file(name), LengthUnit::mm, false);
    EXPECT_EQ(s.mesh.F.rows(), 20) << name;
    EXPECT_LT(vertex_set_distance(s.mesh, m), 2e-9) << name;  // float32 of 20 mm: ~1e-6 mm
    EXPECT_NEAR(signed_volume(s.mesh), v0, 1e-5 * v0) << name;  // winding kept
  }
  EXPECT_EQ(entries(), 2u);  // no temporary left beside the outputs
}

TEST_F(ScanIo, XyzPointCloudWithNormals) {
  std::ostringstream os;
  const TriMesh ico = icosahedron(20.0);
  for (Eigen::Index v = 0; v < ico.V.rows(); ++v)
    os << ico.V(v, 0) << ", " << ico.V(v, 1) << ", " << ico.V(v, 2) << ", " << 2 * ico.V(v, 0) << ", " << 2 * ico.V(v, 1)
       << ", " << 2 * ico.V(v, 2) << "  # vertex\n";
  write_text(file("c.xyz"), "# x y z nx ny nz\n" + os.str());
  const ImportedScan s = import_scan(file("c.xyz"), LengthUnit::mm, false);
  EXPECT_TRUE(s.mesh.is_point_cloud());
  ASSERT_EQ(s.mesh.V.rows(), 12);
  ASSERT_EQ(s.normals.rows(), 12);
  EXPECT_NEAR(s.normals.row(0).norm(), 1.0, 1e-12);  // normals are returned unit length
  EXPECT_NEAR(s.normals.row(0).dot(s.mesh.V.row(0).normalized()), 1.0, 1e-6);  // radial, as written
}

TEST_F(ScanIo, XyzWithTextIsRejectedNamingTheLine) {
  write_text(file("bad.xyz"), "0 0 0\n10 0 0\n0 ten 0\n");
  expect_input_error(file("bad.xyz"), "not a number");
  try {
    (void)import_scan(file("bad.xyz"), LengthUnit::mm, false);
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), file("bad.xyz").string() + ":3");  // the line to fix
  }
}

// ---- write_mesh errors leave nothing behind -----------------------------------------------------

TEST_F(ScanIo, WriteMeshErrorsLeaveNoFile) {
  const TriMesh m = icosahedron(0.020);
  EXPECT_THROW(write_mesh(file("out.obj"), m), InputError);  // only .stl and .ply are written
  TriMesh cloud;
  cloud.V = m.V;
  EXPECT_THROW(write_mesh(file("out.stl"), cloud), InputError);  // a point cloud has no surface
  TriMesh broken = m;
  broken.F(4, 1) = 99;
  EXPECT_THROW(write_mesh(file("out.ply"), broken), InputError);  // index past the last vertex
  EXPECT_THROW(write_mesh(file("missing_dir") / "out.stl", m), InputError);
  EXPECT_EQ(entries(), 0u);  // no output and no temporary after any of the failures
}

// ---- damaged files: refused before the importer sees them -----------------------------------------
// Synthetic files made here from the icosahedron, cut or altered the way a partial download or a bad
// export leaves a scan; each used to crash or hang the importer.

TEST_F(ScanIo, PlyHeaderWithoutEndHeaderIsRejected) {
  std::string text = ascii_ply(icosahedron(20.0));
  text.erase(text.find("end_header\n"), 11);  // header runs straight into the vertex lines
  write_text(file("noend.ply"), text);
  expect_input_error(file("noend.ply"), "no end_header");
  write_text(file("header_only.ply"), "ply\nformat ascii 1.0\nelement vertex 12\nproperty float x\n");
  expect_input_error(file("header_only.ply"), "no end_header");
}

TEST_F(ScanIo, AsciiPlyCutInsideItsVertexListIsRejected) {
  const std::string text = ascii_ply(icosahedron(20.0));
  const auto header_end = text.find("end_header\n") + 11;
  std::size_t cut = header_end;
  for (int line = 0; line < 5; ++line) cut = text.find('\n', cut) + 1;
  write_text(file("cut.ply"), text.substr(0, cut + 7));  // 5 vertices and a piece of the sixth line
  expect_input_error(file("cut.ply"), "vertex record 6");
  write_text(file("cut_at_line.ply"), text.substr(0, cut));  // 5 whole vertex lines of 12
  expect_input_error(file("cut_at_line.ply"), "ascii PLY cut short");
}

TEST_F(ScanIo, AsciiPlyWithADuplicatedLineIsRejected) {
  std::string text = ascii_ply(icosahedron(20.0));
  const auto first = text.find("end_header\n") + 11;
  const auto second = text.find('\n', first) + 1;
  text.insert(second, text.substr(first, second - first));  // the first vertex line twice
  write_text(file("dup.ply"), text);
  expect_input_error(file("dup.ply"), "is not a face record");
  std::string extra = ascii_ply(icosahedron(20.0)) + "3 0 1 2\n";  // one face more than announced
  write_text(file("extra.ply"), extra);
  expect_input_error(file("extra.ply"), "data after the last record");
}

TEST_F(ScanIo, BinaryPlyCutInsideItsFacesIsRejected) {
  write_mesh(file("whole.ply"), icosahedron(0.020));
  std::ifstream in(file("whole.ply"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_text(file("cut.ply"), bytes.substr(0, bytes.size() - 20));  // the last face and a half missing
  expect_input_error(file("cut.ply"), "binary PLY cut short");
  EXPECT_NE(import_scan(file("whole.ply"), LengthUnit::mm, false).mesh.F.rows(), 0);  // the whole file reads
}

TEST_F(ScanIo, AsciiStlCutShortIsRejected) {
  const std::string text = ascii_stl(icosahedron(20.0));
  write_text(file("cut.stl"), text.substr(0, text.size() / 2));
  expect_input_error(file("cut.stl"), "ascii STL cut short");
}

// ---- real scans ---------------------------------------------------------------------------------

namespace {
fs::path shared(const char* rel) { return fs::path(PLANTDEM_SHARED_DATA) / rel; }
}  // namespace

TEST(ScanIoReal, PeachBinaryStlInMetres) {
  const fs::path p = shared("scans/015_peach_google16k_nontextured.stl");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan s = import_scan(p, LengthUnit::m, true);
  EXPECT_EQ(s.raw_face_count, 16384u);  // PROVENANCE.md
  const Eigen::Vector3d ext = (s.mesh.V.colwise().maxCoeff() - s.mesh.V.colwise().minCoeff()).transpose() * 1e3;
  EXPECT_NEAR(ext.x(), 62.1, 0.1);  // PROVENANCE.md dimensions, mm, given to 0.1 mm
  EXPECT_NEAR(ext.y(), 62.6, 0.1);
  EXPECT_NEAR(ext.z(), 58.6, 0.1);
  // Without --units it reads as a 0.0626 mm peach: the unit check must say "metres".
  try {
    (void)import_scan(p, LengthUnit::mm, false);
    FAIL() << "metres read as mm was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("looks like metres"), std::string::npos) << e.what();
  }
}

TEST(ScanIoReal, RangeGridPlyIsAPointCloud) {
  const fs::path p = shared("scans/bun000.ply");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan s = import_scan(p, LengthUnit::m, true);
  EXPECT_TRUE(s.mesh.is_point_cloud());  // range_grid is not a face element
  EXPECT_EQ(s.mesh.V.rows(), 40256);     // PROVENANCE.md
}

TEST(ScanIoReal, DecimatedBunnyPly) {
  const fs::path p = shared("scans/bun_zipper_res4.ply");
  if (!fs::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const ImportedScan s = import_scan(p, LengthUnit::m, true);
  EXPECT_EQ(s.raw_face_count, 948u);  // PROVENANCE.md
  EXPECT_EQ(s.mesh.F.rows(), 948);
}
