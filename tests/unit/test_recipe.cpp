// Recipe parsing: defaults are the paper's, units are converted at the door, and each bad recipe of
// the kinds a user makes (unknown key, a petiole taller than its leaf height, moisture above 100 %, a missing
// scan) is an InputError whose `where` is "FILE:LINE" of the offending key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "builder/recipe.hpp"
#include "solver/error.hpp"

namespace fs = std::filesystem;
using namespace plantdem;
using namespace plantdem::builder;

namespace {

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / ("plantdem_recipe_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path f = dir() / name;
  std::ofstream(f) << text;
  return f;
}

/// Parses `text` and returns the error's `where` (empty if it parsed).
std::string error_where(const std::string& name, const std::string& text, std::string* problem = nullptr) {
  const fs::path f = write(name, text);
  try {
    parse_recipe(f);
  } catch (const InputError& e) {
    if (problem) *problem = e.problem();
    return e.where();
  }
  return "";
}

const char* kSmall = R"(name = "small"
[corm]
dims_mm = [64.26, 64.46, 83.01]
spheres = 20
[moisture]
petiole_percent = 88.34
[[petiole]]
height_cm = 30
leaf_height_cm = 34
)";

}  // namespace

TEST(Recipe, DefaultsAreThePapersAndUnitsBecomeSI) {
  const PlantRecipe r = parse_recipe(write("small.toml", kSmall));
  EXPECT_EQ(r.name, "small");
  EXPECT_DOUBLE_EQ(r.material("corm").density, 1540.0);        // Table 1
  EXPECT_DOUBLE_EQ(r.material("petiole").youngs_modulus, 1.67e8);
  EXPECT_DOUBLE_EQ(r.moisture.corm, 0.7542);                   // 75.42 % as a fraction
  EXPECT_DOUBLE_EQ(r.moisture.petiole, 0.8834);
  EXPECT_DOUBLE_EQ(r.moisture.soil, 0.2105);
  EXPECT_DOUBLE_EQ(r.petiole_petiole.normal_stiffness, 8.15e9);  // calibrated X1
  EXPECT_DOUBLE_EQ(r.petiole_petiole.normal_strength, 1.22e9);   // calibrated X2
  ASSERT_EQ(r.interactions.size(), 8u);                          // Table 2's eight pairs
  EXPECT_DOUBLE_EQ(r.interactions[3].restitution, 0.0891);       // pseudostem-corm
  ASSERT_EQ(r.petioles.size(), 3u);                              // default count
  EXPECT_DOUBLE_EQ(r.petioles[0].height, 0.30);                  // 30 cm from the [[petiole]] entry
  EXPECT_DOUBLE_EQ(r.petioles[0].leaf.height, 0.34);
  EXPECT_NEAR(r.petioles[1].azimuth, 2 * M_PI / 3, 1e-15);       // evenly around the pseudostem
  EXPECT_NEAR(r.mother.dims.z(), 0.08301, 1e-15);
  EXPECT_EQ(r.mother.spheres, 20);
}

TEST(Recipe, UnknownKeyNamesItsLine) {
  std::string problem;
  const std::string text = std::string(kSmall) + "[pseudostem]\ndiameter_mm = 50\ndiamter_mm = 40\n";
  const std::string w = error_where("unknown.toml", text, &problem);
  EXPECT_EQ(w, (dir() / "unknown.toml").string() + ":12");  // the misspelt key's line
  EXPECT_NE(problem.find("diamter_mm"), std::string::npos) << problem;
}

TEST(Recipe, PetioleTallerThanItsLeafNamesTheLine) {
  const std::string text = "[[petiole]]\nheight_cm = 40\nleaf_height_cm = 35\n";
  std::string problem;
  EXPECT_EQ(error_where("taller.toml", text, &problem), (dir() / "taller.toml").string() + ":3");
  EXPECT_NE(problem.find("taller"), std::string::npos) << problem;
}

TEST(Recipe, MoistureAbove100PercentNamesTheLine) {
  const std::string text = "name = \"wet\"\n[moisture]\ncorm_percent = 75.42\npetiole_percent = 120\n";
  std::string problem;
  EXPECT_EQ(error_where("wet.toml", text, &problem), (dir() / "wet.toml").string() + ":4");
  EXPECT_NE(problem.find("0-100"), std::string::npos) << problem;
}

TEST(Recipe, MissingScanNamesTheLine) {
  const std::string text = "# a comment\n[corm]\nunits = \"mm\"\nscan = \"no-such-scan.stl\"\n";
  std::string problem;
  EXPECT_EQ(error_where("noscan.toml", text, &problem), (dir() / "noscan.toml").string() + ":4");
  EXPECT_NE(problem.find("no-such-scan.stl"), std::string::npos) << problem;
}

TEST(Recipe, SyntaxErrorAndWrongTypeNameTheLine) {
  EXPECT_EQ(error_where("syntax.toml", "name = \"x\"\nseed = = 3\n"), (dir() / "syntax.toml").string() + ":2");
  EXPECT_EQ(error_where("type.toml", "[petioles]\ncount = \"three\"\n"), (dir() / "type.toml").string() + ":2");
}

TEST(Recipe, CanonicalTextChangesWithEveryParameter) {
  const PlantRecipe a = parse_recipe(write("a.toml", kSmall));
  PlantRecipe b = a;
  EXPECT_EQ(canonical_text(a), canonical_text(b));
  b.petioles[2].wall += 1e-6;
  EXPECT_NE(canonical_text(a), canonical_text(b));
}

TEST(Library, ExpandsEveryCombinationWithDistinctDeterministicSeeds) {
  write("base.toml", kSmall);
  const fs::path lib = write("lib.toml", R"(recipe = "base.toml"
seed = 5
[vary]
"moisture.petiole_percent" = [80.0, 88.34]
"petioles.count" = [2, 3]
scale = [0.9, 1.0, 1.1]
)");
  const LibraryPlan p = parse_library(lib);
  ASSERT_EQ(p.entries.size(), 12u);
  EXPECT_EQ(p.entries[0].id, "m0001");
  // The last key (sorted: moisture..., petioles.count, scale) varies fastest.
  EXPECT_DOUBLE_EQ(p.entries[1].recipe.scale, 1.0);
  EXPECT_EQ(p.entries[3].recipe.petioles.size(), 3u);
  EXPECT_DOUBLE_EQ(p.entries[6].recipe.moisture.petiole, 0.8834);
  std::set<std::uint64_t> seeds;
  for (const auto& e : p.entries) seeds.insert(e.recipe.seed);
  EXPECT_EQ(seeds.size(), 12u);
  EXPECT_EQ(parse_library(lib).entries[7].recipe.seed, p.entries[7].recipe.seed);  // same file, same seeds
}

TEST(Library, BadVariedValueNamesTheLibraryLine) {
  write("base2.toml", kSmall);
  const fs::path lib = write("lib2.toml", "recipe = \"base2.toml\"\n[vary]\n\"moisture.corm_percent\" = [70.0, 140.0]\n");
  try {
    parse_library(lib);
    FAIL() << "moisture 140 % accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), lib.string() + ":3") << e.what();
  }
}

TEST(Recipe, ShippedRecipesParse) {
  const fs::path models = fs::path(PLANTDEM_SOURCE_DIR) / "models";
  if (!fs::exists(fs::path(PLANTDEM_SOURCE_DIR) / "scans" / "taro-mother-corm.stl"))
    GTEST_SKIP() << "scans/taro-mother-corm.stl not generated";
  const PlantRecipe r = parse_recipe(models / "taro-paper.toml");
  EXPECT_EQ(r.petioles.size(), 3u);
  EXPECT_EQ(r.sisters.size(), 2u);
  EXPECT_EQ(r.mother.spheres, 58);
  EXPECT_EQ(r.mother.scan.filename(), "taro-mother-corm.stl");
  const LibraryPlan lib = parse_library(models / "library-example.toml");
  EXPECT_GE(lib.entries.size(), 12u);  // the sample library expands to at least 12 models
}
