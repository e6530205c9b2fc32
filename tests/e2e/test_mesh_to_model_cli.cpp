// `plantdem mesh-to-model` as a user meets it: the happy path writes a readable model, exports and a
// JSON report with the documented keys; every bad input ends in one line naming the file, a non-zero
// exit code and no output file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;

namespace {

using plantdem::e2e::CliRun;

CliRun run(const std::string& args) { return plantdem::e2e::run_plantdem("mesh-to-model " + args); }

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("m2m", name); }

/// Ascii STL of an ellipsoid with semi-axes a, b, c (in the file's unit), latitude/longitude grid.
void write_ellipsoid_stl(const fs::path& f, double a, double b, double c, int n = 48) {
  std::ofstream o(f);
  o << "solid e\n";
  auto p = [&](int i, int j) {
    const double th = std::numbers::pi * i / n, ph = 2 * std::numbers::pi * j / (2 * n);
    return std::array<double, 3>{a * std::sin(th) * std::cos(ph), b * std::sin(th) * std::sin(ph), c * std::cos(th)};
  };
  auto tri = [&](std::array<double, 3> u, std::array<double, 3> v, std::array<double, 3> w) {
    o << "facet normal 0 0 0\nouter loop\n";
    for (auto& q : {u, v, w}) o << "vertex " << q[0] << ' ' << q[1] << ' ' << q[2] << '\n';
    o << "endloop\nendfacet\n";
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const auto p00 = p(i, j), p10 = p(i + 1, j), p01 = p(i, j + 1), p11 = p(i + 1, j + 1);
      if (i > 0) tri(p00, p10, p01);
      if (i < n - 1) tri(p01, p10, p11);
    }
  o << "endsolid e\n";
}

/// No model, export or report may exist after a failed run.
void expect_no_outputs(const fs::path& d) {
  for (const char* f : {"m.h5", "m.multisphere.txt", "m.spheres.csv", "r.json", "clean.stl"})
    EXPECT_FALSE(fs::exists(d / f)) << f << " left behind";
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary left: " << e.path();
}

void expect_one_line_error(const CliRun& r, const fs::path& file, const std::string& word) {
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("plantdem: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << "error must name the file: " << r.err;
  EXPECT_NE(r.err.find(word), std::string::npos) << "error should say '" << word << "': " << r.err;
  // One line: the error line is the last thing printed and has no embedded newline before its end.
  const auto pos = r.err.find("plantdem: error: ");
  EXPECT_EQ(r.err.find('\n', pos), r.err.size() - 1) << r.err;
}

std::string outputs(const fs::path& d) {
  return "-o " + (d / "m.h5").string() + " --json " + (d / "r.json").string() + " --clean-mesh " +
         (d / "clean.stl").string() + " -q";
}

}  // namespace

TEST(MeshToModelCli, EllipsoidGivesModelExportsAndReport) {
  const fs::path d = fresh_dir("ok");
  const double a = 32.1, b = 32.2, c = 41.5;  // mm: the paper's mother corm as an ellipsoid
  write_ellipsoid_stl(d / "e.stl", a, b, c);
  const CliRun r = run((d / "e.stl").string() + " " + outputs(d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto model = plantdem::io::read_model(d / "m.h5");
  ASSERT_EQ(model.templates.size(), 1u);
  EXPECT_EQ(model.provenance.source_sha256.size(), 64u);
  EXPECT_EQ(model.provenance.parameters.at("spheres"), "58");
  std::ifstream jf(d / "r.json");
  const auto j = nlohmann::json::parse(jf);
  for (const char* k : {"closed", "manifold", "self_intersections", "volume_mm3", "area_mm2", "dims_mm",
                        "hausdorff_mm", "repairs"})
    EXPECT_TRUE(j["clean"].contains(k)) << k;
  for (const char* k : {"spheres", "coverage", "outside_fraction", "gap_mean_mm", "gap_p95_mm"})
    EXPECT_TRUE(j["fill"].contains(k)) << k;
  for (const char* k : {"mass_kg", "com_mm", "inertia_kg_m2"}) EXPECT_TRUE(j["mass"].contains(k)) << k;
  EXPECT_TRUE(j["clean"]["closed"].get<bool>());
  EXPECT_TRUE(j["clean"]["manifold"].get<bool>());
  EXPECT_EQ(j["clean"]["self_intersections"].get<long>(), 0);
  // The polygonal ellipsoid (n = 48) has 0.3 % less volume than the smooth one; cleaning and remeshing
  // keep it within 2 % (the tolerance on a cleaned scan's volume).
  const double v_true = 4.0 / 3.0 * std::numbers::pi * a * b * c;
  EXPECT_NEAR(j["clean"]["volume_mm3"].get<double>(), v_true, 0.02 * v_true);
  // Height along z after alignment: within 1 mm of 2c (the tolerance on its dimensions).
  EXPECT_NEAR(j["clean"]["dims_mm"][2].get<double>(), 2 * c, 1.0);
  // Mass is the cleaned volume times the density exactly (same numbers, one multiplication).
  EXPECT_NEAR(j["mass"]["mass_kg"].get<double>(), j["clean"]["volume_mm3"].get<double>() * 1e-9 * 1540.0, 1e-12);
  EXPECT_LE(j["fill"]["spheres"].get<int>(), 58);
  EXPECT_GE(j["fill"]["coverage"].get<double>(), 0.90);  // 58 spheres on a corm-sized ellipsoid
  EXPECT_LE(j["fill"]["outside_fraction"].get<double>(), 0.03);
  // The spheres carry the real mass: corrected density times summed sphere volume equals the mass.
  const auto& t = model.templates[0];
  EXPECT_NEAR(t.sphere_density * t.sphere_volume_sum, t.mass, 1e-12 * t.mass);
  EXPECT_TRUE(fs::exists(d / "m.multisphere.txt"));
  EXPECT_TRUE(fs::exists(d / "m.spheres.csv"));
  EXPECT_TRUE(fs::exists(d / "clean.stl"));
}

TEST(MeshToModelCli, EmptyFile) {
  const fs::path d = fresh_dir("empty");
  std::ofstream(d / "empty.stl").close();
  const CliRun r = run((d / "empty.stl").string() + " " + outputs(d));
  expect_one_line_error(r, d / "empty.stl", "empty");
  expect_no_outputs(d);
}

TEST(MeshToModelCli, TruncatedBinaryStl) {
  const fs::path d = fresh_dir("trunc");
  std::ofstream o(d / "t.stl", std::ios::binary);
  char header[80] = "binary stl";
  o.write(header, 80);
  const std::uint32_t n = 1000;  // claims 1000 triangles, holds 2
  o.write(reinterpret_cast<const char*>(&n), 4);
  const std::vector<char> tris(2 * 50, 0);
  o.write(tris.data(), static_cast<std::streamsize>(tris.size()));
  o.close();
  const CliRun r = run((d / "t.stl").string() + " " + outputs(d));
  expect_one_line_error(r, d / "t.stl", "truncated");
  expect_no_outputs(d);
}

TEST(MeshToModelCli, NanCoordinates) {
  const fs::path d = fresh_dir("nan");
  write_ellipsoid_stl(d / "n.stl", 30, 30, 40, 12);
  {
    std::ofstream o(d / "n.stl", std::ios::app);  // a second solid with a NaN vertex
    o << "solid bad\nfacet normal 0 0 0\nouter loop\nvertex nan 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
         "endloop\nendfacet\nendsolid bad\n";
  }
  const CliRun r = run((d / "n.stl").string() + " " + outputs(d));
  expect_one_line_error(r, d / "n.stl", "NaN");
  expect_no_outputs(d);
}

TEST(MeshToModelCli, MetresWithoutUnitsIsRefusedAndNamesTheFix) {
  const fs::path d = fresh_dir("metres");
  write_ellipsoid_stl(d / "m_in_metres.stl", 0.0321, 0.0322, 0.0415);
  const CliRun r = run((d / "m_in_metres.stl").string() + " " + outputs(d));
  expect_one_line_error(r, d / "m_in_metres.stl", "--units m");
  expect_no_outputs(d);
  // With the unit given, the same file is a valid corm.
  const CliRun ok = run((d / "m_in_metres.stl").string() + " --units m " + outputs(d));
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(MeshToModelCli, UnknownFormat) {
  const fs::path d = fresh_dir("unknown");
  std::ofstream(d / "scan.foo") << "some bytes that are no mesh\n";
  const CliRun r = run((d / "scan.foo").string() + " " + outputs(d));
  expect_one_line_error(r, d / "scan.foo", "format");
  expect_no_outputs(d);
}

TEST(MeshToModelCli, FlatPatch) {
  const fs::path d = fresh_dir("flat");
  {
    std::ofstream o(d / "flat.stl");
    o << "solid flat\n";
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) {
        const double x = 5.0 * i, y = 5.0 * j;
        o << "facet normal 0 0 1\nouter loop\nvertex " << x << ' ' << y << " 0\nvertex " << x + 5 << ' ' << y
          << " 0\nvertex " << x << ' ' << y + 5 << " 0\nendloop\nendfacet\n";
      }
    o << "endsolid flat\n";
  }
  const CliRun r = run((d / "flat.stl").string() + " " + outputs(d));
  expect_one_line_error(r, d / "flat.stl", "flat");
  expect_no_outputs(d);
}

TEST(MeshToModelCli, ImpossibleDensityNamesTheOption) {
  const fs::path d = fresh_dir("density");
  write_ellipsoid_stl(d / "e.stl", 30, 30, 40, 12);
  const CliRun r = run((d / "e.stl").string() + " --density 1.54 " + outputs(d));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--density"), std::string::npos) << r.err;
  expect_no_outputs(d);
}
