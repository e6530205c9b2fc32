// `plantdem bend` and `plantdem build --target-modulus` as a user runs them:
//  - a recipe gives a JSON report with the documented keys, the curve, no broken bond at the paper's
//    X2, and a curve CSV from which `plantdem modulus` (the paper's eq 3 on a measured curve) gets the
//    same modulus to 1e-6 (same fit, same numbers: only the CSV's 9 digits differ);
//  - a build calibrated to a target modulus writes the chosen stiffness into the model, and `bend` on
//    that model gives the target within 5 % and reports it as its target;
//  - bad input (span longer than the segment, non-positive speed, unknown file type, missing file,
//    non-positive target) ends in one line naming the option or file, exit code 2, nothing written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// One thread: the segments are small, and parallel ctest jobs share the two cores.
CliRun run(const std::string& args) { return plantdem::e2e::run_plantdem(args, "OMP_NUM_THREADS=1"); }

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("bend", name); }

/// A small plant (analytic corm, short petioles): the bending test only reads petiole_1 (26 mm at
/// 5-10 cm, 5 mm wall, 2.5 mm spheres: the paper's defaults).
const char* kRecipe = R"(name = "bend-small"
seed = 5
[corm]
dims_mm = [64.26, 64.46, 83.01]
spheres = 20
[petioles]
count = 2
height_cm = 12
leaf_height_cm = 15
)";

fs::path write_recipe(const fs::path& dir) {
  const fs::path f = dir / "small.toml";
  std::ofstream(f) << kRecipe;
  return f;
}

}  // namespace

TEST(BendCli, RecipeGivesModulusCurveAndReport) {
  const fs::path d = fresh_dir("recipe");
  const fs::path recipe = write_recipe(d);
  const CliRun r = run("bend " + recipe.string() + " -q --json " + (d / "bend.json").string() + " --curve " +
                       (d / "curve.csv").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("modulus_pa = "), std::string::npos);
  const json j = json::parse(slurp(d / "bend.json"));
  for (const char* key : {"modulus_pa", "target_modulus_pa", "relative_error", "span_mm", "span_source", "bonds",
                          "curve", "quasi_static", "simulated_speed_mm_per_min", "rig_speed_mm_per_min"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["modulus_pa"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["target_modulus_pa"].get<double>(), 1.67e8);  // paper Table 1, the material default
  EXPECT_DOUBLE_EQ(j["span_mm"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(j["rig_speed_mm_per_min"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(j["diameter_mm"].get<double>(), 26.0);
  EXPECT_EQ(j["bonds"]["broken"].get<int>(), 0);  // X2 = 1.22e9 Pa: far from breaking in the elastic range
  EXPECT_LT(j["quasi_static"]["kinetic_to_elastic_max_in_fit"].get<double>(), 0.01);
  EXPECT_EQ(j["curve"]["force_n"].size(), j["curve"]["deflection_mm"].size());
  EXPECT_GT(j["curve"]["force_n"].size(), 50u);

  const CliRun m = run("modulus " + (d / "curve.csv").string() + " --span 40 --diameter 26 --wall 5 --json " +
                       (d / "modulus.json").string());
  ASSERT_EQ(m.code, 0) << m.err;
  const json mj = json::parse(slurp(d / "modulus.json"));
  EXPECT_NEAR(mj["modulus_pa"].get<double>() / j["modulus_pa"].get<double>(), 1.0, 1e-6);
  fs::remove_all(d);
}

TEST(BendCli, CalibratedBuildReproducesTargetModulus) {
  const fs::path d = fresh_dir("calibrated");
  const fs::path recipe = write_recipe(d);
  const double target = 1.0e8;
  const CliRun b = run("build " + recipe.string() + " -q --no-exports --target-modulus 1.0e8 -o " +
                       (d / "plant.h5").string() + " --json " + (d / "plant.json").string());
  ASSERT_EQ(b.code, 0) << b.err;
  const json rep = json::parse(slurp(d / "plant.json"));
  ASSERT_TRUE(rep.contains("bend_calibration"));
  const json& c = rep["bend_calibration"];
  EXPECT_NEAR(c["test"]["modulus_pa"].get<double>() / target, 1.0, 0.05);
  const double sn = c["normal_stiffness_n_m3"].get<double>();
  EXPECT_NE(sn, 8.15e9);  // the recipe's X1 does not give 1e8 Pa
  // The model carries the chosen stiffness.
  const plantdem::Model m = plantdem::io::read_model(d / "plant.h5");
  bool found = false;
  for (const auto& k : m.plant.bond_kinds)
    if (k.name == "petiole_petiole") {
      found = true;
      EXPECT_DOUBLE_EQ(k.normal_stiffness, sn);
      EXPECT_DOUBLE_EQ(k.shear_stiffness, c["shear_stiffness_n_m3"].get<double>());
    }
  EXPECT_TRUE(found);
  // The virtual test on the built model gives the target within 5 % and names it as its target.
  const CliRun r = run("bend " + (d / "plant.h5").string() + " -q --json " + (d / "bend.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(d / "bend.json"));
  EXPECT_DOUBLE_EQ(j["target_modulus_pa"].get<double>(), target);
  EXPECT_NEAR(j["modulus_pa"].get<double>() / target, 1.0, 0.05);
  fs::remove_all(d);
}

TEST(BendCli, RefusesBadInputWithOneLine) {
  const fs::path d = fresh_dir("bad");
  const fs::path recipe = write_recipe(d);
  const std::string json_out = " --json " + (d / "out.json").string();
  struct Case {
    std::string args, expect;
  };
  std::ofstream(d / "plant.stl") << "solid x\nendsolid x\n";
  const Case cases[] = {
      {"bend " + recipe.string() + " --span 60", "--span: span 60 mm is longer than the segment"},
      {"bend " + recipe.string() + " --span 45 --length 40", "--span"},
      {"bend " + recipe.string() + " --speed 0", "--speed: is 0 mm/min; the loading speed must be positive"},
      {"bend " + recipe.string() + " --speed -60", "--speed"},
      {"bend " + (d / "plant.stl").string(), "unknown file type '.stl'"},
      {"bend " + (d / "missing.h5").string(), "missing.h5: no such file"},
      {"bend " + recipe.string() + " --target-modulus -1", "--target-modulus"},
      {"bend " + recipe.string() + " --petiole petiole_7", "no petiole 'petiole_7'"},
      {"build " + recipe.string() + " --target-modulus 0 -o " + (d / "p.h5").string(), "--target-modulus"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args + json_out);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / "out.json")) << c.args;
    EXPECT_FALSE(fs::exists(d / "p.h5")) << c.args;
  }
  fs::remove_all(d);
}
