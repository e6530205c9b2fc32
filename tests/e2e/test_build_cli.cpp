// `plantdem build` and `plantdem library` as a user meets them: a recipe becomes a readable plant model
// with XDMF, CSV and LIGGGHTS exports and a JSON report with the documented keys; identical builds are
// identical; each bad recipe (an unknown key, a leaf below its petiole top, moisture over 100 %, a
// missing scan) ends in one line naming FILE:LINE, exit code 2 and no file; a
// 12-model library is the same built on 2 threads, on 1 thread, and under mpirun with 2 ranks, skips
// up-to-date models and resumes after an interruption.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using plantdem::e2e::CliRun;
using plantdem::e2e::slurp;

/// Under AddressSanitizer: Open MPI's components leak at MPI_Finalize and are unloaded before
/// LeakSanitizer reports (their frames read "<unknown module>", so no suppression can name them). The
/// ranks run without the leak check; the sanitizers' other checks stay on. Nothing in other builds.
constexpr const char* kRanksWithoutLeakCheck = "ASAN_OPTIONS=detect_leaks=0 ";

/// plantdem with `args`, after `prefix` (e.g. mpirun) when given.
CliRun run(const std::string& args, const std::string& prefix = "") {
  return plantdem::e2e::run_plantdem(args, prefix);
}

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("build", name); }

void write(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }

/// A plant small enough for a quick test: analytic corm, short petioles, one sister.
const char* kRecipe = R"(name = "small"
seed = 3
[corm]
dims_mm = [64.26, 64.46, 83.01]
spheres = 20
[[sister_corms]]
dims_mm = [32.06, 29.01, 40.85]
spheres = 8
[petioles]
count = 3
height_cm = 12
leaf_height_cm = 15
)";

std::size_t files_in(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

}  // namespace

TEST(BuildCli, WritesModelViewExportsAndReport) {
  const fs::path d = fresh_dir("ok");
  write(d / "r.toml", kRecipe);
  const CliRun r = run("build " + (d / "r.toml").string() + " -o " + (d / "p.h5").string() + " --json " +
                       (d / "p.json").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"p.h5", "p.xdmf", "p.particles.csv", "p.bonds.csv", "p.corm.multisphere.txt", "p.liggghts.data", "p.json"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  const json j = json::parse(slurp(d / "p.json"));
  const int particles = j["particles"]["count"], bonds = j["bonds"]["count"];
  EXPECT_GT(particles, 0);
  int by_kind = 0;
  for (const auto& [k, v] : j["bonds"]["by_kind"].items()) by_kind += v.get<int>();
  EXPECT_EQ(by_kind, bonds);  // the kinds partition the bonds
  EXPECT_EQ(j["bonds"]["paper_count"], 5876);
  for (const auto& o : j["organs"]) {
    // Every organ's particles carry its volume x density within 0.1 %.
    EXPECT_NEAR(o["particle_mass_kg"].get<double>(), o["mass_kg"].get<double>(), 1e-3 * o["mass_kg"].get<double>())
        << o["name"];
  }
  const plantdem::Model m = plantdem::io::read_model(d / "p.h5");
  EXPECT_EQ(static_cast<int>(m.plant.particles.size()), particles);
  EXPECT_EQ(static_cast<int>(m.plant.bonds.size()), bonds);
  EXPECT_EQ(m.provenance.command, "build");
  // CSV: a header and one row per particle / bond.
  std::istringstream pc(slurp(d / "p.particles.csv")), bc(slurp(d / "p.bonds.csv"));
  std::string line;
  int rows = -1;
  while (std::getline(pc, line)) ++rows;
  EXPECT_EQ(rows, particles);
  rows = -1;
  while (std::getline(bc, line)) ++rows;
  EXPECT_EQ(rows, bonds);
  EXPECT_NE(slurp(d / "p.xdmf").find("p.h5:/bonds/pair"), std::string::npos);
}

TEST(BuildCli, IdenticalBuildsHashIdentically) {
  const fs::path d = fresh_dir("same");
  write(d / "r.toml", kRecipe);
  for (const char* n : {"a", "b"}) {
    const CliRun r =
        run("build " + (d / "r.toml").string() + " -o " + (d / (std::string(n) + ".h5")).string() +
            " --no-exports -q --json " + (d / (std::string(n) + ".json")).string());
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const json a = json::parse(slurp(d / "a.json")), b = json::parse(slurp(d / "b.json"));
  EXPECT_EQ(a["model_fingerprint"], b["model_fingerprint"]);
  EXPECT_EQ(a["bonds"], b["bonds"]);
}

TEST(BuildCli, BadRecipesNameTheLineAndWriteNothing) {
  const fs::path d = fresh_dir("bad");
  struct Case {
    std::string name, text;
    int line;
  };
  const std::vector<Case> cases = {
      {"unknown", std::string(kRecipe) + "colour = \"green\"\n", 0},                      // top-level key after [petioles]
      {"taller", "[[petiole]]\nheight_cm = 30\nleaf_height_cm = 20\n", 3},
      {"moisture", "[moisture]\ncorm_percent = 101\n", 2},
      {"noscan", "[corm]\nscan = \"missing.stl\"\n", 2},
  };
  for (const auto& c : cases) {
    const fs::path out = d / "out";
    fs::create_directories(out);
    write(d / (c.name + ".toml"), c.text);
    const CliRun r = run("build " + (d / (c.name + ".toml")).string() + " -o " + (out / "p.h5").string() +
                         " --json " + (out / "p.json").string());
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    // A key after [petioles] belongs to [petioles]: the unknown key is on the recipe's last line.
    const int line = c.line > 0 ? c.line : 13;
    EXPECT_NE(r.err.find(c.name + ".toml:" + std::to_string(line)), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(files_in(out), 0u) << c.name << ": something was written";
  }
}

namespace {

void write_library(const fs::path& d) {
  write(d / "base.toml", kRecipe);
  write(d / "lib.toml", R"(recipe = "base.toml"
seed = 11
[vary]
"moisture.petiole_percent" = [80.0, 88.34]
"petioles.count" = [2, 3]
scale = [0.9, 1.0, 1.1]
)");
}

}  // namespace

TEST(LibraryCli, ParallelSerialAndResumedCatalogsAreIdentical) {
  const fs::path d = fresh_dir("lib");
  write_library(d);
  const std::string lib = (d / "lib.toml").string();
  CliRun r = run("library " + lib + " -o " + (d / "par").string() + " --threads 2 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("library " + lib + " -o " + (d / "ser").string() + " --threads 1 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(d / "par" / "catalog.csv");
  EXPECT_EQ(csv, slurp(d / "ser" / "catalog.csv"));
  EXPECT_EQ(slurp(d / "par" / "catalog.json"), slurp(d / "ser" / "catalog.json"));
  const json cat = json::parse(slurp(d / "par" / "catalog.json"));
  ASSERT_EQ(cat["models"].size(), 12u);
  EXPECT_EQ(cat["models"][11]["id"], "m0012");
  EXPECT_TRUE(fs::exists(d / "par" / "m0012.h5"));

  // Up to date: nothing rebuilt.
  r = run("library " + lib + " -o " + (d / "par").string() + " --threads 2 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("0 built, 12 up to date"), std::string::npos) << r.err;
  // An interrupted run: one model never finished (no report). The re-run builds that one only.
  fs::remove(d / "par" / "m0005.json");
  fs::remove(d / "par" / "m0005.h5");
  r = run("library " + lib + " -o " + (d / "par").string() + " --threads 2 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 built, 11 up to date"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "par" / "catalog.csv"), csv);
  // A changed input rebuilds exactly the models it touches.
  write(d / "base.toml", std::string(kRecipe) + "wall_mm = 4.5\n");  // lands in [petioles]
  r = run("library " + lib + " -o " + (d / "par").string() + " --threads 2 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("12 built, 0 up to date"), std::string::npos) << r.err;
}

TEST(LibraryCli, MpiTaskFarmWithTwoRanksGivesTheSerialCatalog) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  const fs::path d = fresh_dir("mpi");
  write_library(d);
  const std::string lib = (d / "lib.toml").string();
  CliRun r = run("library " + lib + " -o " + (d / "ser").string() + " --threads 1 --no-exports");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("library " + lib + " -o " + (d / "mpi").string() + " --threads 1 --no-exports",
          std::string(kRanksWithoutLeakCheck) + "mpirun --allow-run-as-root --oversubscribe -np 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("rank 1/2"), std::string::npos) << "two ranks took part: " << r.err;
  EXPECT_EQ(slurp(d / "mpi" / "catalog.csv"), slurp(d / "ser" / "catalog.csv"));
  EXPECT_EQ(slurp(d / "mpi" / "catalog.json"), slurp(d / "ser" / "catalog.json"));
}

TEST(BuildCli, SisterCormsFromTheirOwnScansKeepTheirVolumeAndAreBondedToTheMother) {
  // Sister corms from their own scans. The two synthetic sister scans in scans/ (PLY and OBJ,
  // with scanner artefacts) go through mesh-to-model's cleaning; their truth files give the clean volume.
  const fs::path d = fresh_dir("sisters");
  const fs::path scans = fs::path(PLANTDEM_SOURCE_DIR) / "scans";
  write(d / "r.toml", "name = \"sisters\"\nseed = 3\n[corm]\ndims_mm = [64.26, 64.46, 83.01]\nspheres = 20\n"
                      "[[sister_corms]]\nscan = \"" + (scans / "taro-sister-corm-1.ply").string() +
                      "\"\nunits = \"mm\"\nspheres = 8\n"
                      "[[sister_corms]]\nscan = \"" + (scans / "taro-sister-corm-2.obj").string() +
                      "\"\nunits = \"mm\"\nspheres = 8\nazimuth_deg = 90\n"
                      "[petioles]\ncount = 3\nheight_cm = 12\nleaf_height_cm = 15\n");
  const CliRun r = run("build " + (d / "r.toml").string() + " -o " + (d / "p.h5").string() +
                       " --no-exports -q --json " + (d / "p.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(d / "p.json"));
  const std::map<std::string, std::string> truth = {{"sister_corm_1", "taro-sister-corm-1.ply.truth.json"},
                                                    {"sister_corm_2", "taro-sister-corm-2.obj.truth.json"}};
  int found = 0;
  for (const auto& o : j["organs"]) {
    const auto t = truth.find(o["name"].get<std::string>());
    if (t == truth.end()) continue;
    ++found;
    const double v_true = json::parse(slurp(scans / t->second))["true_volume_mm3"].get<double>() * 1e-9;
    // The same 2 % volume tolerance mesh-to-model meets on every sample scan (noise and hole filling).
    EXPECT_NEAR(o["volume_m3"].get<double>(), v_true, 0.02 * v_true) << o["name"];
    // Density correction: the particles carry the organ's mass within 0.1 %.
    EXPECT_NEAR(o["particle_mass_kg"].get<double>(), o["mass_kg"].get<double>(), 1e-3 * o["mass_kg"].get<double>());
  }
  EXPECT_EQ(found, 2);
  // Both sisters touch the mother, so there are sister-mother bonds (kind sister_mother).
  EXPECT_GT(j["bonds"]["by_kind"]["sister_mother"].get<int>(), 0);
}
