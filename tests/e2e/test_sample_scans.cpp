// Property tests over every sample scan bundled in scans/ (SYNTHETIC scans from `plantdem synth-scan`,
// see scans/PROVENANCE.md), each checked against its own `<file>.truth.json`:
//   import -> clean (or reconstruct a point cloud, then clean) -> closed, 2-manifold, outward, no
//   self-intersections; volume within 2 % and each principal-frame dimension within 1 mm of the truth.
// The scans are found by globbing the folder, so a scan added there is tested without touching this
// file. The raw scan is also checked to be broken in the ways its sidecar says, so a pass means the
// cleaning repaired something rather than that the input was already clean.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "builder/clean.hpp"
#include "builder/mass_properties.hpp"
#include "builder/scan_io.hpp"

namespace plantdem::builder {
namespace {

namespace fs = std::filesystem;

const fs::path kScans = fs::path(PLANTDEM_SOURCE_DIR) / "scans";

std::vector<fs::path> sample_scans() {
  static const std::set<std::string> formats{".stl", ".ply", ".obj", ".off", ".xyz"};
  std::vector<fs::path> found;
  if (fs::is_directory(kScans))
    for (const auto& e : fs::directory_iterator(kScans)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (e.is_regular_file() && formats.count(ext)) found.push_back(e.path());
    }
  std::sort(found.begin(), found.end());  // a stable test order and stable test names
  return found;
}

nlohmann::json truth_of(const fs::path& scan) {
  fs::path sidecar = scan;
  sidecar += ".truth.json";
  std::ifstream in(sidecar);
  if (!in) return nullptr;
  return nlohmann::json::parse(in);
}

std::string test_name(const ::testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.filename().string();
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

class SampleScan : public ::testing::TestWithParam<fs::path> {};

TEST_P(SampleScan, CleansToAClosedMeshWithTheTrueVolumeAndDimensions) {
  const fs::path file = GetParam();
  const nlohmann::json truth = truth_of(file);
  ASSERT_FALSE(truth.is_null()) << file << " has no .truth.json sidecar";
  ASSERT_EQ(truth.at("synthetic"), true);
  ASSERT_EQ(truth.at("units"), "mm");
  const double true_volume_mm3 = truth.at("true_volume_mm3").get<double>();
  const auto true_dims_mm = truth.at("true_dims_mm").get<std::vector<double>>();
  ASSERT_EQ(true_dims_mm.size(), 3u);
  const auto& art = truth.at("artefacts");

  // As a user runs it: no --units, so the default (mm) and the 5-500 mm plausibility check apply.
  const ImportedScan in = import_scan(file, LengthUnit::mm, /*unit_given=*/false);
  const bool points = in.mesh.is_point_cloud();
  ASSERT_EQ(points, truth.at("format") == "xyz-points") << "a point cloud exactly when the generator wrote one";

  // The raw scan is dirty: spikes and islands stick out beyond the true extents by far more than the
  // 1 mm tolerance below (a spike is a quarter of the height long, the table lies 3 % of it below), and
  // a mesh with holes or fins is not closed.
  if (art.at("spikes").get<int>() > 0 || art.at("islands").get<int>() > 0) {
    const Eigen::Vector3d raw = extents(in.mesh) * 1e3;
    EXPECT_GT((raw - Eigen::Vector3d(true_dims_mm[0], true_dims_mm[1], true_dims_mm[2])).maxCoeff(), 2.0)
        << "raw extents " << raw.transpose();
  }
  if (!points && (art.at("holes").get<int>() > 0 || art.at("non_manifold_edges").get<int>() > 0)) {
    EXPECT_FALSE(is_closed(in.mesh) && is_manifold(in.mesh)) << "the raw mesh should need repair";
  }

  CleanReport report;
  TriMesh cleaned;
  if (points) {
    const TriMesh surface = reconstruct_surface(in.mesh.V, in.normals, report);
    cleaned = clean_mesh(surface, CleanOptions{}, report);
  } else {
    cleaned = clean_mesh(in.mesh, CleanOptions{}, report);
  }

  // The guarantees of the clean stage (closed, manifold, no self-intersection, outward), checked
  // independently of its own report.
  EXPECT_TRUE(is_closed(cleaned));
  EXPECT_TRUE(is_manifold(cleaned));
  EXPECT_EQ(count_self_intersections(cleaned), 0);
  EXPECT_TRUE(report.closed && report.manifold && report.outward) << "the report agrees with the checks";

  // Outward: the divergence-theorem volume of an outward mesh is positive. Within 2 % of the clean
  // surface's volume (the tolerance on a cleaned scan): the scan's noise (0.1 mm) and hole filling move it
  // far less, so this fails when islands, spikes or fins survive or the remesh shrinks the corm.
  const MassProperties mp = mass_properties(cleaned, 1540.0);
  const double volume_mm3 = mp.volume * 1e9;
  EXPECT_GT(volume_mm3, 0.0) << "inward faces";
  EXPECT_NEAR(volume_mm3, true_volume_mm3, 0.02 * true_volume_mm3) << "volume, mm^3";

  // Principal-frame dimensions (length >= width, height along z) within 1 mm of the truth, which the
  // generator measures along its own axes: its clean corm is mirror-symmetric, so those are principal.
  const Eigen::Vector3d dims = extents(transformed(cleaned, principal_frame(cleaned))) * 1e3;
  const char* axis[] = {"length (x)", "width (y)", "height (z)"};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(dims[k], true_dims_mm[static_cast<std::size_t>(k)], 1.0) << axis[k] << ", mm";

  // The margins, for whoever tunes the cleaning next.
  std::printf("  %s: volume %+.2f %%, dims %+.2f %+.2f %+.2f mm vs truth, %ld faces\n",
              file.filename().string().c_str(), 100.0 * (volume_mm3 / true_volume_mm3 - 1.0),
              dims[0] - true_dims_mm[0], dims[1] - true_dims_mm[1], dims[2] - true_dims_mm[2],
              static_cast<long>(cleaned.F.rows()));
}

INSTANTIATE_TEST_SUITE_P(Bundled, SampleScan, ::testing::ValuesIn(sample_scans()), test_name);

TEST(SampleScans, FolderHoldsSyntheticScansOfEveryKindWithProvenance) {
  const auto scans = sample_scans();
  std::set<std::string> formats;
  for (const auto& s : scans) {
    formats.insert(s.extension().string());
    const auto truth = truth_of(s);
    ASSERT_FALSE(truth.is_null()) << s << " has no .truth.json sidecar";
    EXPECT_EQ(truth.at("synthetic"), true) << s;
    // Kept small for the repository (the sample scans are examples, not a data set).
    EXPECT_LT(fs::file_size(s), 2u * 1024u * 1024u) << s;
  }
  // Every reader path the property test exercises: binary STL, PLY, OBJ, OFF and a point cloud.
  for (const char* ext : {".stl", ".ply", ".obj", ".off", ".xyz"}) EXPECT_TRUE(formats.count(ext)) << ext;

  std::ifstream in(kScans / "PROVENANCE.md");
  ASSERT_TRUE(in) << "scans/PROVENANCE.md missing";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("SYNTHETIC"), std::string::npos) << "the provenance must say the scans are synthetic";
  for (const auto& s : scans)
    EXPECT_NE(text.find("plantdem synth-scan -o scans/" + s.filename().string()), std::string::npos)
        << "no regeneration command for " << s.filename();
}

}  // namespace
}  // namespace plantdem::builder
